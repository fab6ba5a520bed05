import { centredMovingAverage } from '../../src/analysis/moving-average.ts';
import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import { FPS, N_STREAMS, STREAMS } from '../../src/core/streams.ts';
import type { Motion } from '../../src/core/types.ts';
import { LaggedCorrelation } from '../../src/evaluation/cross-correlation.ts';
import {
  bandPower,
  MOTION_BANDS,
  PULSE_BAND,
  PooledSd,
  PulseSync,
  peakWithin,
  velocityExtrema,
  vowelOnsets,
} from '../../src/evaluation/laugh-metrics.ts';
import {
  DEFAULT_CRITERIA,
  distanceOf,
  laughSystem,
  laughVerdict,
  meetsTarget,
} from '../../src/evaluation/laugh-verdict.ts';
import { type LaughMotion, laughMotion, MotionStats } from '../../src/evaluation/motion-metrics.ts';
import { welchPsd } from '../../src/evaluation/spectral.ts';

const TP = STREAMS.indexOf('torso_pitch');
const HP = STREAMS.indexOf('head_pitch');

const sine = (f: number, n: number, amp = 1, phase = 0) =>
  Float64Array.from({ length: n }, (_, k) => amp * Math.sin((2 * Math.PI * f * k) / FPS + phase));

/** Smooth random signal: white noise through a 9-frame moving average. */
function smoothNoise(rng: Rng, n: number): Float64Array {
  return centredMovingAverage(
    Float64Array.from({ length: n }, () => rng.normal()),
    4,
  );
}

/** A running sum (deg) whose forward difference times fps is the given velocity. */
function integrate(v: ArrayLike<number>): Float64Array {
  const x = new Float64Array(v.length + 1);
  for (let i = 0; i < v.length; i++) x[i + 1] = x[i] + v[i] / FPS;
  return x;
}

describe('3-6 Hz band power', () => {
  it('holds all the power of a 4.5 Hz sine and none of a 10 Hz one', () => {
    const p45 = welchPsd(sine(4.5, 2000, 2), { fs: FPS, nperseg: 256 });
    const total45 = bandPower(p45, 0, FPS / 2);
    expect(bandPower(p45, 3, 6) / total45).toBeGreaterThan(0.99);
    // Parseval: a sine of amplitude 2 has power 2 (deg^2).
    expect(total45).toBeCloseTo(2, 1);
    const p10 = welchPsd(sine(10, 2000), { fs: FPS, nperseg: 256 });
    expect(bandPower(p10, 3, 6) / bandPower(p10, 0, FPS / 2)).toBeLessThan(1e-3);
  });
});

describe('pooled within-episode sd', () => {
  it('ignores each episode mean and pools the rest', () => {
    const a = new PooledSd();
    const b = new PooledSd();
    a.add([1, -1, 1, -1]);
    a.add([3, 5, 3, 5]);
    b.add([1, -1, 1, -1]);
    b.add([-1, 1, -1, 1]);
    expect(a.result()).toBeCloseTo(b.result(), 12);
    expect(a.result()).toBeCloseTo(Math.sqrt(8 / 6), 12);
  });

  it('gives sd ratio 2 and power ratio 4 for motion scaled by 2 (plus per-episode offsets)', () => {
    const rng = new Rng(3);
    const real = new MotionStats(FPS);
    const sys = new MotionStats(FPS);
    for (let e = 0; e < 4; e++) {
      const m: Motion = { fps: FPS, streams: Array.from({ length: N_STREAMS }, () => smoothNoise(rng, 600)) };
      const scaled: Motion = { fps: FPS, streams: m.streams.map((s) => s.map((v) => 2 * v + 5 * e)) };
      real.add(m, null);
      sys.add(scaled, null);
    }
    const s = laughSystem(laughMotion(real), [laughMotion(sys)]);
    for (let c = 0; c < N_STREAMS; c++) {
      expect(s.sdRatio[c]).toBeCloseTo(2, 10);
      expect(s.bandPowerRatio[c]).toBeCloseTo(4, 6);
    }
  });
});

describe('power by band', () => {
  it('puts a 4.5 Hz shake in the pulse band and a 2 Hz sway in the body band, and reads a halved shake as 0.25', () => {
    const real = new MotionStats(FPS);
    const sys = new MotionStats(FPS);
    const n = 1500;
    const wave = (hz: number, deg: number) =>
      Float64Array.from({ length: n }, (_, t) => deg * Math.sin((2 * Math.PI * hz * t) / FPS));
    for (let e = 0; e < 2; e++) {
      const shake = wave(4.5, 2);
      const sway = wave(2, 3);
      const streams = (k: number) =>
        Array.from({ length: N_STREAMS }, () => Float64Array.from(shake, (v, t) => k * v + sway[t]));
      real.add({ fps: FPS, streams: streams(1) }, null);
      sys.add({ fps: FPS, streams: streams(0.5) }, null);
    }
    const r = laughMotion(real);
    const pulse = MOTION_BANDS.findIndex(([lo, hi]) => lo === PULSE_BAND[0] && hi === PULSE_BAND[1]);
    const body = MOTION_BANDS.findIndex(([lo, hi]) => lo <= 2 && hi >= 2);
    const split = r.bandSplit[TP];
    // Each sinusoid's power (amplitude^2 / 2) lies in its own band.
    expect(split[pulse]).toBeCloseTo(2, 0);
    expect(split[body]).toBeCloseTo(4.5, 0);
    expect(split[pulse]).toBeCloseTo(r.bandPower[TP], 12);
    const s = laughSystem(r, [laughMotion(sys)]);
    expect(s.bandSplitRatio[TP][pulse]).toBeCloseTo(0.25, 2);
    expect(s.bandSplitRatio[TP][body]).toBeCloseTo(1, 2);
  });
});

describe('correlation peaks within +-0.3 s', () => {
  it('a delayed copy peaks at its delay with r ~ 1; beyond 0.3 s it is not found', () => {
    const rng = new Rng(5);
    const x = smoothNoise(rng, 3000);
    for (const [d, inside] of [
      [15, true],
      [-10, true],
      [50, false],
    ] as const) {
      const lc = new LaggedCorrelation(Math.round(0.5 * FPS));
      // y(t) = x(t - d): y follows x by d frames.
      const y = Float64Array.from(x, (_, t) => x[(t - d + x.length) % x.length]);
      lc.add(x, y);
      const p = peakWithin(lc.result(), lc.maxLag, FPS, 0.3);
      if (inside) {
        expect(p.lagSeconds).toBeCloseTo(d / FPS, 12);
        expect(p.r).toBeGreaterThan(0.98);
      } else {
        expect(Math.abs(p.lagSeconds)).toBeLessThanOrEqual(0.3 + 1e-12);
        expect(p.r).toBeLessThan(0.5);
      }
    }
  });

  it('head pitch following torso pitch by 80 ms: head~torso peak at +0.08 s, r ~ 1', () => {
    const rng = new Rng(6);
    const st = new MotionStats(FPS);
    for (let e = 0; e < 3; e++) {
      const torso = smoothNoise(rng, 1000);
      const streams = Array.from({ length: N_STREAMS }, () => smoothNoise(rng, 1000));
      streams[TP] = torso;
      streams[HP] = Float64Array.from(torso, (_, t) => -torso[Math.max(0, t - 10)]);
      st.add({ fps: FPS, streams }, null);
    }
    const lm = laughMotion(st);
    expect(lm.headTorso[0].lagSeconds).toBeCloseTo(0.08, 12);
    expect(lm.headTorso[0].r).toBeLessThan(-0.97);
    expect(Math.abs(lm.headTorso[1].r)).toBeLessThan(0.2);
  });
});

describe('laugh-pulse sync', () => {
  /** Episodes of 8 s with vowel onsets ~0.45 s apart (jittered). */
  function onsetLists(rng: Rng, episodes: number): number[][] {
    return Array.from({ length: episodes }, () => {
      const out: number[] = [];
      for (let t = 0.3 + rng.uniform(0, 0.2); t < 7.7; t += rng.uniform(0.3, 0.6)) out.push(t);
      return out;
    });
  }

  it('a backward velocity peak at every onset: hit rate 1 and excess > 0.5', () => {
    const rng = new Rng(7);
    const n = 8 * FPS;
    const lists = onsetLists(rng, 10);
    // Through MotionStats: the torso pitch angle whose velocity has the peaks.
    const st = new MotionStats(FPS);
    for (const [e, onsets] of lists.entries()) {
      const v = new Float64Array(n - 1);
      for (const t0 of onsets)
        for (let i = 0; i < v.length; i++) v[i] -= 40 * Math.exp(-0.5 * (((i + 0.5) / FPS - t0) / 0.02) ** 2);
      const streams: Float64Array[] = Array.from({ length: N_STREAMS }, () => new Float64Array(n));
      streams[TP] = integrate(v);
      st.add({ fps: FPS, streams }, null, { onsets, rng: new Rng(1).fork(e) });
    }
    const r = laughMotion(st).pulseSync;
    expect(r.onsets).toBe(lists.flat().length);
    for (const pol of ['any', 'backward'] as const) {
      expect(r[pol].hitRate).toBe(1);
      expect(r[pol].excess).toBeGreaterThan(0.5);
    }
    expect(r.forward.hitRate).toBe(0);
  });

  it('an oscillator unrelated to the onsets scores excess ~ 0 (while its plain hit rate is high)', () => {
    const rng = new Rng(8);
    const n = 8 * FPS;
    const ps = new PulseSync();
    for (const [e, onsets] of onsetLists(rng, 40).entries()) {
      const x = sine(4.6, n, 2, rng.uniform(0, 2 * Math.PI));
      const v = Float64Array.from({ length: n - 1 }, (_, i) => (x[i + 1] - x[i]) * FPS);
      ps.add(v, FPS, onsets, new Rng(1).fork(e));
    }
    const r = ps.result();
    expect(r.any.hitRate).toBeGreaterThan(0.9);
    for (const pol of ['any', 'forward', 'backward'] as const)
      expect(Math.abs(r[pol].excess)).toBeLessThan(0.05);
  });

  it('the still pose has no extrema; frame noise is smoothed away before extrema are found', () => {
    expect(velocityExtrema(new Float64Array(100), FPS)).toEqual([]);
    const rng = new Rng(9);
    const noisy = Float64Array.from(sine(4.5, 1000, 10), (v) => v + rng.normal(0, 4));
    const raw = velocityExtrema(noisy, FPS).length;
    const smooth = velocityExtrema(centredMovingAverage(noisy, 4), FPS).length;
    // Two |v| maxima per 4.5 Hz cycle = 72 in 8 s; the raw noise adds hundreds more.
    expect(raw).toBeGreaterThan(250);
    expect(smooth).toBeGreaterThanOrEqual(72);
    expect(smooth).toBeLessThan(110);
  });

  it('vowel onsets are the starts of a, e, ic, o phones', () => {
    const ph = (label: string, start: number) =>
      ({ label, intensity: 'low', start, end: start + 0.1 }) as never;
    expect(
      vowelOnsets([ph('sil', 0), ph('a', 0.1), ph('fricative', 0.2), ph('ic', 0.3), ph('o', 0.4)]),
    ).toEqual([0.1, 0.3, 0.4]);
  });

  it('the smoothing moving average is centred and keeps constants', () => {
    expect(Array.from(centredMovingAverage([1, 1, 1, 1], 1))).toEqual([1, 1, 1, 1]);
    expect(Array.from(centredMovingAverage([0, 0, 3, 0, 0], 1))).toEqual([0, 1, 1, 1, 0]);
  });
});

describe('done-when verdict', () => {
  const sync = (excess: number) => ({
    onsets: 100,
    any: { hitRate: 0.9, chanceRate: 0.9 - excess, excess },
    forward: { hitRate: 0.3, chanceRate: 0.4, excess: -0.1 },
    backward: { hitRate: 0.5 + excess, chanceRate: 0.5, excess },
  });
  const lm = (sd: number, power: number, re: number, rh: number, ex: number): LaughMotion => ({
    sd: [2 * sd, 1, 1, 2 * sd, 1, 1],
    bandPower: [0.1 * power, 1, 1, 0.1 * power, 1, 1],
    bandSplit: [0.1 * power, 1, 1, 0.1 * power, 1, 1].map((p) => [1, 1, p, 1]),
    energyTorso: { r: re, lagSeconds: 0.1 },
    headTorso: [
      { r: rh, lagSeconds: 0.2 },
      { r: 0, lagSeconds: 0 },
      { r: 0, lagSeconds: 0 },
    ],
    pulseSync: sync(ex),
  });
  const real = lm(1, 1, -0.5, 0.6, 0.3);
  const systems = (ct: LaughMotion) => ({
    lhmm: laughSystem(real, [lm(0.9, 1.1, -0.45, 0.55, 0.28)]),
    tplhmm: laughSystem(real, [lm(0.8, 0.9, -0.4, 0.5, 0.27)]),
    ctplhmm: laughSystem(real, [ct]),
    still: laughSystem(real, [lm(0, 0, 0, 0, 0)]),
    oscillator: laughSystem(real, [lm(0.5, 1.5, 0.02, -0.02, 0.01)]),
  });

  it('passes a model near the real motion that beats both baselines', () => {
    const v = laughVerdict('smooth', real, systems(lm(1.2, 0.8, -0.42, 0.5, 0.27)), ['ctplhmm']);
    expect(v.rows.map((r) => r.metric)).toHaveLength(7);
    expect(v.rows.every((r) => r.meets.ctplhmm === true)).toBe(true);
    expect(v.rows.every((r) => r.pass)).toBe(true);
    expect(v.pass).toBe(true);
    expect(v.rows[6].metric).toContain('backward');
  });

  it('fails on a wrong sign, a ratio out of range, a sync off by > 15%, or a model losing to a baseline', () => {
    const v = laughVerdict('smooth', real, systems(lm(0.3, 0.8, 0.05, 0.5, 0.2)), ['ctplhmm']);
    const by = Object.fromEntries(v.rows.map((r) => [r.metric, r]));
    expect(by['sd ratio head pitch'].meets.ctplhmm).toBe(false);
    expect(by['sd ratio head pitch'].beats.ctplhmm).toBe(false); // |ln 0.3| > |ln 0.5| (oscillator)
    expect(by['3-6 Hz power ratio torso pitch'].meets.ctplhmm).toBe(true);
    expect(by['energy->torso pitch vel. peak r'].meets.ctplhmm).toBe(false);
    expect(by['head->torso pitch vel. peak r'].pass).toBe(true);
    expect(v.rows[6].meets.ctplhmm).toBe(false); // |0.2 - 0.3| > 0.15 * 0.3
    expect(v.pass).toBe(false);
    const ct = v.perModel.find((m) => m.model === 'ctplhmm')!;
    expect(ct.meetsAll).toBe(false);
    expect(ct.failures.some((f) => f.startsWith('sd ratio head pitch'))).toBe(true);
  });

  it('distance and target rules', () => {
    expect(distanceOf('ratio', 2, 1)).toBeCloseTo(Math.log(2), 12);
    expect(distanceOf('ratio', 0.5, 1)).toBeCloseTo(Math.log(2), 12);
    expect(distanceOf('ratio', 0, 1)).toBe(Number.POSITIVE_INFINITY);
    expect(meetsTarget('ratio', 2, 1, DEFAULT_CRITERIA)).toBe(true);
    expect(meetsTarget('ratio', 2.01, 1, DEFAULT_CRITERIA)).toBe(false);
    expect(meetsTarget('correlation', -0.1, 0.05, DEFAULT_CRITERIA)).toBe(false); // within 0.15 but wrong sign
    expect(meetsTarget('correlation', 0.6, 0.46, DEFAULT_CRITERIA)).toBe(true);
    expect(meetsTarget('sync', 0.26, 0.3, DEFAULT_CRITERIA)).toBe(true);
    expect(meetsTarget('sync', 0.25, 0.3, DEFAULT_CRITERIA)).toBe(false);
  });

  it('averages ratios over seeds geometrically', () => {
    const s = laughSystem(real, [lm(2, 1, -0.5, 0.6, 0.3), lm(0.5, 1, -0.5, 0.6, 0.3)]);
    expect(s.sdRatio[HP]).toBeCloseTo(1, 12);
    expect(s.seeds).toBe(2);
  });
});

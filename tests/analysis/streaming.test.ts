import { describe, expect, it } from 'vitest';
import { LAUGH_PITCH_RANGE } from '../../src/analysis/laugh-pitch-range.ts';
import { praatIntensity } from '../../src/analysis/praat-intensity.ts';
import { globalPeakOf, praatPitch } from '../../src/analysis/praat-pitch.ts';
import { type StreamFrame, StreamingAnalyser, type StreamingOptions } from '../../src/analysis/streaming.ts';
import { Rng } from '../../src/core/prng.ts';
import { failUnreadable } from './fail-unreadable.ts';
import { fixtureSamples, loadFixture } from './praat-fixtures.ts';

function stream(x: Float64Array, fs: number, opts: StreamingOptions, block = 128, seed = 0) {
  const s = new StreamingAnalyser(fs, opts);
  const frames: StreamFrame[] = [];
  /** Samples pushed when each frame became final. */
  const seenAt: number[] = [];
  const rng = new Rng(seed);
  for (let i = 0; i < x.length; ) {
    const n = seed ? 1 + rng.int(700) : block;
    const got = s.push(x.subarray(i, i + n));
    i = Math.min(x.length, i + n);
    for (const f of got) {
      frames.push(f);
      seenAt.push(i);
    }
  }
  frames.push(...s.flush());
  return { frames, seenAt, analyser: s };
}

const CASES = [
  'speech_44k',
  'speech_8k',
  'vibrato_44k',
  'octave_44k',
  'real_korymath_justforlaughs__example_audio',
];

describe('streaming analyser vs offline', () => {
  for (const name of CASES) {
    const fx = loadFixture(name);
    const x = fixtureSamples(fx);
    if (typeof x === 'string') {
      failUnreadable(name, x);
      continue;
    }
    it(`${name}: with enough look-ahead (lag 10) and the same global peak it equals the offline analysis`, () => {
      const p = praatPitch(x, fx.fs, LAUGH_PITCH_RANGE);
      const { frames } = stream(x, fx.fs, { lag: 10, phase: p.t1, globalPeak: globalPeakOf(x) });
      expect(frames.length).toBe(p.nFrames);
      for (let k = 0; k < p.nFrames; k++) {
        expect(frames[k].time).toBeCloseTo(p.t1 + k * p.dt, 12);
        expect(frames[k].f0).toBe(p.f0[k]);
      }
      const it2 = praatIntensity(x, fx.fs);
      const di = stream(x, fx.fs, { lag: 10, phase: it2.t1, globalPeak: globalPeakOf(x) }).frames;
      for (let k = 0; k < it2.nFrames; k++) expect(di[k].db).toBe(it2.db[k]);
    });

    it(`${name}: at the default lag (3 frames) it differs only next to voicing boundaries`, () => {
      const p = praatPitch(x, fx.fs, LAUGH_PITCH_RANGE);
      const { frames } = stream(x, fx.fs, { phase: p.t1, globalPeak: globalPeakOf(x) });
      const change: number[] = [];
      for (let k = 1; k < p.nFrames; k++) if (p.f0[k] > 0 !== p.f0[k - 1] > 0) change.push(k);
      let differ = 0;
      for (let k = 0; k < p.nFrames; k++) {
        if (frames[k].f0 === p.f0[k]) continue;
        differ++;
        const near = change.some((c) => Math.abs(c - k) <= 8);
        expect(near, `frame ${k} differs away from any voicing boundary`).toBe(true);
      }
      expect(differ / p.nFrames).toBeLessThan(0.02);
    });
  }

  it('running global peak (live default): >= 95% of frames as offline on a real laugh', () => {
    const fx = loadFixture('real_korymath_justforlaughs__example_audio');
    const x = fixtureSamples(fx);
    if (typeof x === 'string') return;
    const p = praatPitch(x, fx.fs, LAUGH_PITCH_RANGE);
    const { frames } = stream(x, fx.fs, { phase: p.t1 });
    let same = 0;
    for (let k = 0; k < p.nFrames; k++) if (frames[k].f0 === p.f0[k]) same++;
    // This recording starts quietly and gets loud later, the worst case for a running peak (95.3 %).
    expect(same / p.nFrames).toBeGreaterThanOrEqual(0.95);
  });

  it('block sizes do not change the output; the measured latency is the stated one', () => {
    const fx = loadFixture('speech_48k');
    const x = fixtureSamples(fx) as Float64Array;
    for (const lag of [0, 1, 5]) {
      const a0 = stream(x, fx.fs, { lag });
      const b0 = stream(x, fx.fs, { lag }, 128, 5 + lag);
      expect(b0.frames).toEqual(a0.frames);
      let worst0 = 0;
      a0.seenAt.forEach((n, k) => {
        worst0 = Math.max(worst0, n / fx.fs - a0.frames[k].time);
      });
      expect(worst0).toBeLessThanOrEqual(a0.analyser.latencySeconds + 128 / fx.fs + 1e-9);
    }
    const a = stream(x, fx.fs, {});
    const b = stream(x, fx.fs, {}, 128, 17);
    expect(b.frames).toEqual(a.frames);
    // Motion grid: frame k at k / 125 s.
    for (const [k, f] of a.frames.entries()) expect(f.time).toBeCloseTo(k / 125, 12);
    const stated = a.analyser.latencySeconds;
    let worst = 0;
    let best = Number.POSITIVE_INFINITY;
    a.seenAt.forEach((n, k) => {
      const late = n / fx.fs - a.frames[k].time;
      worst = Math.max(worst, late);
      best = Math.min(best, late);
    });
    // Final values arrive within the stated latency plus one 128-sample block, never before it.
    expect(worst).toBeLessThanOrEqual(stated + 128 / fx.fs + 1e-9);
    expect(best).toBeGreaterThanOrEqual(stated - 1e-9);
    expect(stated).toBeCloseTo(0.02 + 3 * 0.008, 3);
    expect(worst * 1000).toBeLessThan(50);
  });
});

import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import type { PhoneSegment } from '../../src/core/types.ts';
import { type Bundle, parseBundle, resolveGenerator, serializeBundle } from '../../src/models/bundle.ts';
import { pchip, runKnots, smoothStateMeans } from '../../src/synthesis/smooth-curve.ts';
import { nearestState, synthesize, synthesizeDetailed } from '../../src/synthesis/synthesize.ts';
import { smallBundle } from '../models/bundle-fixture.ts';
import { syntheticEpisode } from '../models/synthetic-episodes.ts';

const MODELS = ['lhmm', 'tplhmm', 'ctplhmm'] as const;

/** The chains a segment was drawn from (its generator's model of the segment's type). */
function chainsOf(b: Bundle, seg: { key: string; model: string }) {
  const { entry } = resolveGenerator(b, seg.key);
  return seg.model === 'lhmm'
    ? entry.lhmm!.chains
    : seg.model === 'tplhmm'
      ? entry.tplhmm!.chains
      : entry.ctplhmm!.chains;
}

describe('synthesis', () => {
  const bundle = smallBundle();
  const { episode, features } = syntheticEpisode(900, 8);
  const phones: PhoneSegment[] = episode.phones;

  it('is deterministic for a seed, differs across seeds, and survives a bundle round trip', () => {
    const again = parseBundle(serializeBundle(bundle));
    for (const model of MODELS) {
      const a = synthesize(bundle, { phones, features }, { model, seed: 3 });
      const b = synthesize(again, { phones, features }, { model, seed: 3 });
      const c = synthesize(bundle, { phones, features }, { model, seed: 4 });
      expect(a.fps).toBe(125);
      expect(a.streams).toHaveLength(6);
      expect(a.streams[0].length).toBe(Math.round(8 * 125));
      for (let s = 0; s < 6; s++) expect(Array.from(b.streams[s])).toEqual(Array.from(a.streams[s]));
      expect(Array.from(c.streams[0])).not.toEqual(Array.from(a.streams[0]));
    }
  });

  it("'means' outputs the sampled states' means, using each segment's generator and the topology", () => {
    for (const model of MODELS) {
      const d = synthesizeDetailed(bundle, { phones, features }, { model, seed: 5, output: 'means' });
      for (const seg of d.segments) {
        const chains = chainsOf(bundle, seg);
        for (let c = 0; c < 6; c++)
          for (let t = seg.start; t < seg.end; t++) {
            const s = d.states[c][t];
            expect(d.means[c][t]).toBe(chains[c].means[s]);
            expect(d.streams[c][t]).toBe(d.posture[c][t] + d.means[c][t]);
            if (t > seg.start) expect(chains[c].succ[d.states[c][t - 1]]).toContain(s);
          }
      }
    }
  });

  it('starts every segment at the state nearest the previous segment end (no jump at phone boundaries)', () => {
    for (const model of MODELS) {
      const d = synthesizeDetailed(bundle, { phones, features }, { model, seed: 6, output: 'means' });
      expect(d.segments.length).toBeGreaterThan(3);
      for (const seg of d.segments.slice(1)) {
        const chains = chainsOf(bundle, seg);
        for (let c = 0; c < 6; c++) {
          const prev = d.means[c][seg.start - 1];
          const jump = Math.abs(d.means[c][seg.start] - prev);
          const best = Math.min(...chains[c].means.map((m) => Math.abs(m - prev)));
          expect(jump).toBe(best);
        }
      }
    }
  });

  it("'smooth' is continuous: state-mean steps are spread out, extremes are kept", () => {
    const d = synthesizeDetailed(bundle, { phones, features }, { model: 'tplhmm', seed: 8 });
    for (let c = 0; c < 6; c++) {
      const m = d.means[c];
      const s = d.streams[c].map((v, t) => v - d.posture[c][t]);
      let maxMeanStep = 0;
      let maxSmoothStep = 0;
      for (let t = 1; t < m.length; t++) {
        maxMeanStep = Math.max(maxMeanStep, Math.abs(m[t] - m[t - 1]));
        maxSmoothStep = Math.max(maxSmoothStep, Math.abs(s[t] - s[t - 1]));
      }
      expect(maxSmoothStep).toBeLessThanOrEqual(maxMeanStep + 1e-9);
      // Steps are spread over the runs: far fewer frames move by half the largest state step.
      const big = (x: Float64Array) =>
        x.reduce((n, v, t) => n + (t > 0 && Math.abs(v - x[t - 1]) >= 0.5 * maxMeanStep ? 1 : 0), 0);
      expect(big(s)).toBeLessThan(0.5 * big(m));
      // The shake keeps its amplitude: the curve stays within the state-mean extremes but for the
      // low-pass's overshoot after the sharpest steps (a 4th-order Butterworth's, about a tenth of a step).
      const range = Math.max(...m) - Math.min(...m);
      expect(Math.max(...s)).toBeLessThanOrEqual(Math.max(...m) + 0.15 * range);
      expect(Math.min(...s)).toBeGreaterThanOrEqual(Math.min(...m) - 0.15 * range);
      expect(Math.max(...s) - Math.min(...s)).toBeGreaterThan(0.8 * range);
      const rms = (x: ArrayLike<number>) => {
        const a = Array.from(x);
        const mu = a.reduce((p, q) => p + q, 0) / a.length;
        return Math.sqrt(a.reduce((p, q) => p + (q - mu) ** 2, 0) / a.length);
      };
      // The low-pass costs little of the interpolated shake's RMS, even on this fast-switching toy bundle.
      const k = runKnots(m);
      expect(rms(s)).toBeGreaterThan(0.88 * rms(pchip(k.x, k.y, m.length)));
    }
  });

  it('synthesizes from phones alone (average context), and audio features change the TPLHMM output', () => {
    for (const model of MODELS) {
      const a = synthesize(bundle, { phones }, { model, seed: 9 });
      expect(a.streams[0].length).toBe(1000);
      for (const s of a.streams) for (const v of s) expect(Number.isFinite(v)).toBe(true);
    }
    const without = synthesize(bundle, { phones }, { model: 'tplhmm', seed: 9 });
    const withF = synthesize(bundle, { phones, features }, { model: 'tplhmm', seed: 9 });
    expect(Array.from(withF.streams[0])).not.toEqual(Array.from(without.streams[0]));
  });

  it('fills gaps between phones with silence and rejects features at another frame rate', () => {
    const gappy: PhoneSegment[] = [
      { label: 'a', intensity: 'high', start: 0.5, end: 1 },
      { label: 'e', intensity: 'high', start: 1.4, end: 2 },
    ];
    const d = synthesizeDetailed(bundle, { phones: gappy }, { model: 'lhmm', seed: 1 });
    expect(d.segments.map((s) => s.key)).toEqual(['sil', 'a:high', 'sil', 'e:high']);
    expect(d.streams[0].length).toBe(250);
    expect(() =>
      synthesize(bundle, { phones, features: { ...features, fps: 100 } }, { model: 'lhmm', seed: 1 }),
    ).toThrow(/fps/);
  });

  it('scales the excursion around the rest pose by expressiveness (0 = still, 2 = twice as far)', () => {
    const rest = resolveGenerator(bundle, 'sil').entry.posture?.map((v) => v ?? 0) ?? [];
    const base = synthesize(bundle, { phones, features }, { model: 'tplhmm', seed: 5 });
    const still = synthesize(bundle, { phones, features }, { model: 'tplhmm', seed: 5, expressiveness: 0 });
    const big = synthesize(bundle, { phones, features }, { model: 'tplhmm', seed: 5, expressiveness: 2 });
    for (let c = 0; c < 6; c++)
      for (let t = 0; t < base.streams[c].length; t += 37) {
        expect(still.streams[c][t]).toBeCloseTo(rest[c], 12);
        expect(big.streams[c][t] - rest[c]).toBeCloseTo(2 * (base.streams[c][t] - rest[c]), 9);
      }
    expect(() =>
      synthesize(bundle, { phones }, { model: 'lhmm', seed: 1, expressiveness: Number.NaN }),
    ).toThrow(/expressiveness/);
    expect(() => synthesize(bundle, { phones }, { model: 'lhmm', seed: 1, expressiveness: 9 })).toThrow(
      /expressiveness/,
    );
  });
});

describe('posture track', () => {
  it('adds each generator mean posture, smoothed so that it never jumps at phone boundaries', () => {
    const bundle = smallBundle();
    const d = synthesizeDetailed(
      bundle,
      { phones: syntheticEpisode(901, 6).episode.phones },
      { model: 'lhmm', seed: 1 },
    );
    for (let c = 0; c < 6; c++) {
      let maxStep = 0;
      for (let t = 1; t < d.posture[c].length; t++)
        maxStep = Math.max(maxStep, Math.abs(d.posture[c][t] - d.posture[c][t - 1]));
      const values = Object.values(bundle.generators).flatMap((g) => (g.posture ? [g.posture[c]] : []));
      const spread = Math.max(...values) - Math.min(...values);
      // A step between two generators' postures becomes a ramp over at least one moving-average window.
      expect(maxStep).toBeLessThanOrEqual(spread / bundle.postureWindow + 1e-12);
    }
  });
});

describe('smooth curve', () => {
  it('passes through every run centre, never overshoots, and is exact on a constant', () => {
    const v = [0, 0, 0, 2, 2, 5, 5, 5, 5, 1, 1, 1];
    const { x, y } = runKnots(v);
    expect(Array.from(x)).toEqual([1, 3.5, 6.5, 10]);
    expect(Array.from(y)).toEqual([0, 2, 5, 1]);
    const s = pchip(x, y, v.length);
    expect(s[1]).toBe(0);
    expect(s[10]).toBe(1);
    for (let t = 0; t < v.length; t++) {
      expect(s[t]).toBeLessThanOrEqual(5);
      expect(s[t]).toBeGreaterThanOrEqual(0);
    }
    // Monotone between knots 0 -> 2 -> 5 (rising), then falling to 1.
    for (let t = 2; t <= 6; t++) expect(s[t]).toBeGreaterThanOrEqual(s[t - 1]);
    for (let t = 8; t <= 10; t++) expect(s[t]).toBeLessThanOrEqual(s[t - 1]);
    expect(Array.from(smoothStateMeans([3, 3, 3]))).toEqual([3, 3, 3]);
  });

  it('turns one-frame state visits into a swing, not a twitch', () => {
    // Two one-frame visits in a row (+1 then -1): the interpolant swings by 2 in one frame.
    const v = [...new Array(10).fill(0), 1, -1, ...new Array(10).fill(0)];
    const { x, y } = runKnots(v);
    const raw = pchip(x, y, v.length);
    const s = smoothStateMeans(v);
    const maxStep = (a: ArrayLike<number>) => {
      let m = 0;
      for (let t = 1; t < a.length; t++) m = Math.max(m, Math.abs(a[t] - a[t - 1]));
      return m;
    };
    expect(maxStep(raw)).toBeGreaterThan(1.5);
    expect(maxStep(s)).toBeLessThan(0.5 * maxStep(raw));
    // The swing is still there, in place, antisymmetric about its centre (zero phase: up to the ends'
    // padding), and settles back to 0.
    expect(Math.max(...s)).toBeGreaterThan(0.2);
    expect(s.indexOf(Math.max(...s))).toBeLessThanOrEqual(10);
    for (let t = 0; t < v.length; t++) expect(Math.abs(s[t] + s[v.length - 1 - t])).toBeLessThan(0.02);
    expect(Math.abs(s[0])).toBeLessThan(0.02);
  });
});

describe('synthesis sampler', () => {
  it('draws LHMM transitions with the model frequencies (chi-square over the allowed moves)', () => {
    const bundle = smallBundle();
    const seconds = 400;
    const d = synthesizeDetailed(
      bundle,
      { phones: [{ label: 'sil', intensity: null, start: 0, end: seconds }] },
      { model: 'lhmm', seed: 2, output: 'means' },
    );
    let chi2 = 0;
    let df = 0;
    for (let c = 0; c < 6; c++) {
      const chain = bundle.generators.sil.lhmm!.chains[c];
      const counts = chain.succ.map((r) => new Array<number>(r.length).fill(0));
      const path = d.states[c];
      for (let t = 1; t < path.length; t++) {
        const k = chain.succ[path[t - 1]].indexOf(path[t]);
        expect(k).toBeGreaterThanOrEqual(0);
        counts[path[t - 1]][k]++;
      }
      for (let i = 0; i < chain.nStates; i++) {
        const n = counts[i].reduce((a, b) => a + b, 0);
        const z = chain.A[i].reduce((a, b) => a + b, 0);
        let cells = 0;
        let rest = 0;
        let restE = 0;
        for (let k = 0; k < counts[i].length; k++) {
          const e = (n * chain.A[i][k]) / z;
          if (e < 5) {
            // Pool the rare moves of the row into one cell.
            rest += counts[i][k];
            restE += e;
            continue;
          }
          chi2 += (counts[i][k] - e) ** 2 / e;
          cells++;
        }
        if (restE >= 5) {
          chi2 += (rest - restE) ** 2 / restE;
          cells++;
        } else expect(rest).toBeLessThan(restE + 10);
        if (cells > 0) df += cells - 1;
      }
    }
    // Upper 0.1% point of chi-square(df) via Wilson-Hilferty.
    const z999 = 3.090232;
    const crit = df * (1 - 2 / (9 * df) + z999 * Math.sqrt(2 / (9 * df))) ** 3;
    expect(df).toBeGreaterThanOrEqual(6);
    expect(chi2).toBeLessThan(crit);
  });
});

describe('segment start state', () => {
  // A loop template's means: mid, up, high, down, mid, down, low, up (the intervals are used twice).
  const means = Float64Array.from([0, 0.5, 1, 0.5, 0, -0.5, -1, -0.5]);
  it('is the nearest state, and among tied states the one moving the way the motion was going', () => {
    expect(nearestState(means, 0.45, 1)).toBe(1);
    expect(nearestState(means, 0.45, -1)).toBe(3);
    expect(nearestState(means, -0.55, -1)).toBe(5);
    expect(nearestState(means, -0.55, 1)).toBe(7);
    expect(nearestState(means, 0.02, -1)).toBe(4);
    // Not moving yet: the first nearest; a unique nearest state wins whatever the direction.
    expect(nearestState(means, 0.45, 0)).toBe(1);
    expect(nearestState(means, 0.95, 1)).toBe(2);
  });

  it('keeps the shake going across short phones (the amplitude of a run of 0.1 s phones)', () => {
    // 60 s of 0.1 s phones alternating between two generators: with the first tied state always taken,
    // every restart climbed the rising branch again and the shake shrank.
    const phones = Array.from({ length: 600 }, (_, i) => ({
      label: i % 2 ? ('fricative' as const) : ('ic' as const),
      intensity: 'low' as const,
      start: i * 0.1,
      end: (i + 1) * 0.1,
    }));
    // The shipped chains, synthesized the paper's way (each segment restarts at the nearest state).
    const shipped = parseBundle(readFileSync('models/default.json', 'utf8'), 'models/default.json');
    const restart: Bundle = { ...shipped, chainState: 'restart' };
    const d = synthesizeDetailed(restart, { phones }, { model: 'lhmm', seed: 3, output: 'means' });
    for (let c = 0; c < 6; c++) {
      const m = d.means[c];
      const mu = m.reduce((a, b) => a + b, 0) / m.length;
      // The shake is centred: restarts no longer pile up on one branch of the loop.
      const sd = Math.sqrt(m.reduce((a, b) => a + (b - mu) ** 2, 0) / m.length);
      const lo = Math.min(...m);
      const hi = Math.max(...m);
      expect(Math.abs(mu - (lo + hi) / 2), `stream ${c}`).toBeLessThan(0.25 * (hi - lo));
      expect(sd, `stream ${c}`).toBeGreaterThan(0.15 * (hi - lo));
    }
  });
});

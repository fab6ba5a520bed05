import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import {
  bestCorrelation,
  mainComponent,
  mBest,
  periodNorm,
  projectPeriodic,
  properFactors,
  smallToLarge,
} from '../../src/evaluation/periodicity-transform.ts';

const FPS = 125;

function sine(n: number, f: number, amp: number, phase = 0): Float64Array {
  return Float64Array.from({ length: n }, (_, k) => amp * Math.sin((2 * Math.PI * f * k) / FPS + phase));
}
function dot(a: ArrayLike<number>, b: ArrayLike<number>): number {
  let s = 0;
  for (let i = 0; i < a.length; i++) s += a[i] * b[i];
  return s;
}

describe('projection onto P_p (algorithms.md 4.1)', () => {
  const rng = new Rng(3);
  const x = Float64Array.from({ length: 203 }, () => rng.normal());
  const y = Float64Array.from({ length: 203 }, () => rng.normal());
  it('returns a p-periodic sequence exactly (residual 0)', () => {
    const pattern = [1.5, -2, 0.25, 3, -1, 0.5, 7];
    const s = Float64Array.from({ length: 100 }, (_, k) => pattern[k % 7]);
    const b = projectPeriodic(s, 7);
    for (let k = 0; k < s.length; k++) expect(b[k]).toBeCloseTo(s[k], 13);
  });
  it('is idempotent and self-adjoint, also when p does not divide N', () => {
    for (const p of [1, 4, 7, 31, 50]) {
      const b = projectPeriodic(x, p);
      const bb = projectPeriodic(b, p);
      for (let k = 0; k < b.length; k++) expect(bb[k]).toBeCloseTo(b[k], 12);
      expect(dot(projectPeriodic(x, p), y)).toBeCloseTo(dot(x, projectPeriodic(y, p)), 10);
      // The residual is orthogonal to the subspace.
      const r = x.map((v, k) => v - b[k]);
      expect(dot(r, b)).toBeCloseTo(0, 10);
    }
  });
  it('nests P_p in P_mp: the norm onto P_mp is at least that onto P_p', () => {
    for (const p of [3, 5, 10]) {
      expect(periodNorm(projectPeriodic(x, 2 * p))).toBeGreaterThanOrEqual(
        periodNorm(projectPeriodic(x, p)) - 1e-12,
      );
    }
  });
  it('proper factors include 1 and exclude p', () => {
    expect(properFactors(12)).toEqual([1, 2, 3, 4, 6]);
    expect(properFactors(7)).toEqual([1]);
  });
});

describe('main component by the bias-corrected score (algorithms.md 4.3-4.4)', () => {
  it('recovers 1, 2.5, 4, 6.25 and 8 Hz under 30% noise (fractional rule within 1/p*, 2.5% at 1 Hz)', () => {
    const rng = new Rng(11);
    for (const f of [1, 2.5, 4, 6.25, 8, 11]) {
      for (const n of [500, 750]) {
        const x = sine(n, f, 2, rng.uniform(0, 6.28)).map((v) => v + rng.normal(0, 0.3 * 2));
        const c = mainComponent(x, { fps: FPS });
        expect(c.rule).toBe('fractional');
        const err = Math.abs(c.frequency - f) / f;
        // With only 4 cycles of 1 Hz the score is flat near the top and bins/N tilts it a little short.
        expect(err).toBeLessThan(f === 1 ? 0.025 : 1 / c.period);
      }
    }
  });
  it('the integer rule of algorithms.md 4.4 picks a multiple when the true period is not an integer', () => {
    // 8 Hz at 125 fps is T = 15.625: 3T = 46.9 is nearly an integer and captures the sine best.
    const rng = new Rng(12);
    const x = sine(500, 8, 2, 0.3).map((v) => v + rng.normal(0, 0.6));
    expect(mainComponent(x, { fps: FPS, rule: 'integer' }).period).toBe(47);
    expect(mainComponent(x, { fps: FPS, rule: 'fractional' }).frequency).toBeCloseTo(8, 1);
    // For an integer true period both rules agree.
    const y = sine(500, 6.25, 2, 0.3).map((v) => v + rng.normal(0, 0.6));
    expect(mainComponent(y, { fps: FPS, rule: 'integer' }).period).toBe(20);
  });
  it('finds the fundamental of a 4 Hz sine plus its 2nd harmonic, where plain M-best picks a multiple', () => {
    const rng = new Rng(2);
    const n = 375;
    const x = Float64Array.from(
      { length: n },
      (_, k) =>
        Math.sin((2 * Math.PI * 4 * k) / FPS) +
        0.6 * Math.sin((2 * Math.PI * 8 * k) / FPS + 1) +
        rng.normal(0, 0.4),
    );
    const c = mainComponent(x, { fps: FPS });
    expect(Math.abs(c.frequency - 4) / 4).toBeLessThan(1 / c.period);
    expect(Math.abs(mainComponent(x, { fps: FPS, rule: 'integer' }).period - 31)).toBeLessThanOrEqual(0);
    // Bias of 4.3: M-best's strongest entry is a multiple of the true period (31.25): 125 = 4 T.
    expect(mainComponent(x, { fps: FPS, rule: 'mbest' }).period).toBe(125);
  });
  it('amplitude ~ a and energy ~ a^2/2 for a sine of integer period', () => {
    for (const [p, a] of [
      [25, 3],
      [40, 0.7],
      [16, 10],
    ]) {
      const x = sine(8 * p, FPS / p, a, 0.4);
      const c = mainComponent(x, { fps: FPS, linearDetrend: false, rule: 'integer' });
      expect(c.period).toBe(p);
      const fr = mainComponent(x, { fps: FPS, linearDetrend: false });
      expect(Math.abs(fr.amplitude - a) / a).toBeLessThan(0.05);
      expect(Math.abs(c.amplitude - a) / a).toBeLessThan(0.02);
      expect(Math.abs(c.energy - (a * a) / 2) / ((a * a) / 2)).toBeLessThan(1e-9);
      expect(c.energyFraction).toBeCloseTo(1, 9);
    }
  });
  it('recovers the stronger of two periodic components and its amplitude, with noise', () => {
    const rng = new Rng(4);
    const n = 600;
    // 5 Hz (p = 25) of amplitude 2 plus 2 Hz... (p = 62.5 non-integer) of amplitude 0.8 plus noise.
    const x = Float64Array.from(
      { length: n },
      (_, k) =>
        2 * Math.sin((2 * Math.PI * k) / 25) +
        0.8 * Math.sin((2 * Math.PI * 2 * k) / FPS) +
        rng.normal(0, 0.3),
    );
    for (const rule of ['fractional', 'integer'] as const) {
      const c = mainComponent(x, { fps: FPS, rule });
      expect(Math.abs(c.period - 25)).toBeLessThan(0.1);
      expect(Math.abs(c.amplitude - 2) / 2).toBeLessThan(0.12);
    }
  });
  it('returns rule none for a flat or too-short segment', () => {
    expect(mainComponent(new Float64Array(200).fill(3), { fps: FPS }).rule).toBe('none');
    expect(mainComponent(sine(15, 4, 1), { fps: FPS }).rule).toBe('none');
  });
});

describe('faithful MATLAB ports (algorithms.md 4.2)', () => {
  it('mbest finds both periods of a sum of two periodic sequences', () => {
    const rng = new Rng(8);
    const a = Array.from({ length: 7 }, () => rng.normal());
    const b = Array.from({ length: 11 }, () => rng.normal());
    const s = Float64Array.from({ length: 7 * 11 * 3 }, (_, k) => a[k % 7] + b[k % 11] + rng.normal(0, 0.05));
    const periods = mBest(s, 5).map((c) => c.period);
    // Each found period is 7, 11 or a multiple of one of them; 7 and 11 themselves appear after refinement.
    expect(periods).toContain(7);
    expect(periods).toContain(11);
  });
  it('small2large and bestcorrelation find the period of a periodic sequence', () => {
    const pattern = [0, 3, 1, -2, -1, 4, 2, -3, 0];
    const s = Float64Array.from({ length: 180 }, (_, k) => pattern[k % 9] - 4 / 9);
    const s2l = smallToLarge(s, 0.1);
    expect(s2l.map((c) => c.period)).toContain(9);
    // Best-correlation first takes p = 3 (one phase class of period 3 sums larger), then 9.
    const bc = bestCorrelation(s);
    expect(bc.map((c) => c.period)).toContain(9);
    // Projection powers are fractions of the original norm.
    for (const c of s2l) expect(c.power).toBeLessThanOrEqual(1 + 1e-12);
  });
});

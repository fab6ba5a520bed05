import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import { LaggedCorrelation, peakOf } from '../../src/evaluation/cross-correlation.ts';
import { derivatives, wasserstein1 } from '../../src/evaluation/distribution-distance.ts';
import { logSpectralDistance, WelchAccumulator, welchPsd } from '../../src/evaluation/spectral.ts';

const ref = JSON.parse(
  readFileSync(new URL('../fixtures/evaluation/scipy-reference.json', import.meta.url), 'utf8'),
);

describe('Welch PSD and log-spectral distance', () => {
  it('matches scipy.signal.welch (hann, nperseg 256, 50% overlap, density)', () => {
    const w = ref.welchPsd;
    const psd = welchPsd(w.x, { fs: w.fs, nperseg: w.nperseg });
    expect(psd.freqs.length).toBe(w.freqs.length);
    let maxP = 0;
    for (const v of w.power) maxP = Math.max(maxP, v);
    for (let k = 0; k < w.freqs.length; k++) {
      expect(psd.freqs[k]).toBeCloseTo(w.freqs[k], 12);
      expect(Math.abs(psd.power[k] - w.power[k])).toBeLessThan(1e-10 * maxP);
    }
  });
  it('integrates to the variance (Parseval) and peaks at the sine frequency', () => {
    const rng = new Rng(1);
    const x = Float64Array.from(
      { length: 2048 },
      (_, k) => 2 * Math.sin((2 * Math.PI * 5 * k) / 125) + rng.normal(0, 0.1),
    );
    const psd = welchPsd(x, { fs: 125 });
    let area = 0;
    let peak = 0;
    for (let k = 0; k < psd.power.length; k++) {
      area += psd.power[k] * (125 / 256);
      if (psd.power[k] > psd.power[peak]) peak = k;
    }
    expect(area).toBeCloseTo(2 + 0.01, 1);
    expect(psd.freqs[peak]).toBeCloseTo(5, 0);
  });
  it('LSD is 0 for identical spectra, 10|log10 g^2| for a gain g, and large for a still signal', () => {
    const rng = new Rng(2);
    const x = Float64Array.from({ length: 1000 }, () => rng.normal());
    const a = welchPsd(x, { fs: 125 });
    expect(logSpectralDistance(a, a)).toBe(0);
    const b = welchPsd(
      x.map((v) => 3 * v),
      { fs: 125 },
    );
    expect(logSpectralDistance(a, b)).toBeCloseTo(20 * Math.log10(3), 4);
    const still = welchPsd(new Float64Array(1000), { fs: 125 });
    expect(logSpectralDistance(a, still)).toBeGreaterThan(55);
  });
  it('the accumulator averages segments over several signals', () => {
    const rng = new Rng(3);
    const x = Float64Array.from({ length: 512 }, () => rng.normal());
    const acc = new WelchAccumulator({ fs: 125 });
    acc.add(x);
    acc.add(x);
    const one = welchPsd(x, { fs: 125 });
    const two = acc.result();
    expect(two.segments).toBe(2 * one.segments);
    for (let k = 0; k < one.power.length; k++) expect(two.power[k]).toBeCloseTo(one.power[k], 12);
  });
});

describe('Wasserstein-1 and derivatives', () => {
  it('matches scipy.stats.wasserstein_distance', () => {
    for (const c of ref.wasserstein) expect(wasserstein1(c.a, c.b)).toBeCloseTo(c.w1, 12);
  });
  it('is a shift for translated samples and 0 for equal ones', () => {
    const a = [1, 5, 2, 8, 3];
    expect(wasserstein1(a, a)).toBe(0);
    expect(
      wasserstein1(
        a,
        a.map((v) => v + 2.5),
      ),
    ).toBeCloseTo(2.5, 12);
    expect(wasserstein1([0], [1, 3])).toBeCloseTo(2, 12);
  });
  it('derivatives of a ramp and a parabola', () => {
    const x = Float64Array.from({ length: 10 }, (_, k) => (k / 125) ** 2 * 3);
    const { velocity, acceleration } = derivatives(x, 125);
    expect(velocity.length).toBe(9);
    for (const a of acceleration) expect(a).toBeCloseTo(6, 8);
  });
});

describe('lagged cross-correlation', () => {
  it('finds the lag of a delayed copy and ignores a constant signal', () => {
    const rng = new Rng(4);
    const n = 1000;
    const x = Float64Array.from({ length: n }, () => rng.normal());
    const y = Float64Array.from({ length: n }, (_, t) => (t >= 10 ? x[t - 10] : 0) + rng.normal(0, 0.2));
    const lc = new LaggedCorrelation(30);
    lc.add(x, y);
    const r = lc.result();
    const peak = peakOf(r, 30, 125);
    expect(peak.lagSeconds).toBeCloseTo(10 / 125, 10);
    expect(peak.r).toBeGreaterThan(0.9);
    const still = new LaggedCorrelation(30);
    still.add(x, new Float64Array(n).fill(2));
    for (const v of still.result()) expect(v).toBe(0);
  });
});

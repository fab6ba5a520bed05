import { describe, expect, it } from 'vitest';
import { besselI0, besselI0AS } from '../../src/analysis/bessel.ts';
import { minimizeBrent } from '../../src/analysis/brent.ts';
import { CosineTransform } from '../../src/analysis/cosine-transform.ts';
import { RealFft } from '../../src/analysis/fft.ts';
import { interpolateSinc } from '../../src/analysis/sinc-interpolation.ts';
import { Rng } from '../../src/core/prng.ts';

function naiveDft(x: Float64Array): { re: Float64Array; im: Float64Array } {
  const n = x.length;
  const re = new Float64Array(n / 2 + 1);
  const im = new Float64Array(n / 2 + 1);
  for (let k = 0; k <= n / 2; k++)
    for (let j = 0; j < n; j++) {
      re[k] += x[j] * Math.cos((2 * Math.PI * j * k) / n);
      im[k] -= x[j] * Math.sin((2 * Math.PI * j * k) / n);
    }
  return { re, im };
}

describe('RealFft', () => {
  it('matches a direct DFT and inverts, for sizes 2^k, 3 * 2^k and 5 * 2^k from 4 to 3072', () => {
    const rng = new Rng(7);
    for (const n of [
      4, 6, 8, 10, 12, 16, 20, 24, 40, 48, 64, 80, 96, 160, 256, 320, 384, 640, 1024, 2560, 3072,
    ]) {
      const x = new Float64Array(n);
      for (let i = 0; i < n; i++) x[i] = rng.normal();
      const f = new RealFft(n);
      const re = new Float64Array(n / 2 + 1);
      const im = new Float64Array(n / 2 + 1);
      f.forward(x, re, im);
      const d = naiveDft(x);
      for (let k = 0; k <= n / 2; k++) {
        expect(Math.abs(re[k] - d.re[k])).toBeLessThan(1e-9 * Math.sqrt(n));
        expect(Math.abs(im[k] - d.im[k])).toBeLessThan(1e-9 * Math.sqrt(n));
      }
      const back = new Float64Array(n);
      f.inverse(re, im, back);
      for (let i = 0; i < n; i++) expect(Math.abs(back[i] - x[i])).toBeLessThan(1e-12);
    }
  });

  it('zero-pads input shorter than half the size (pruned first stage) like a direct DFT', () => {
    const rng = new Rng(11);
    for (const [n, len] of [
      [64, 20],
      [64, 32],
      [256, 100],
      [4096, 1764],
      [3072, 1764],
      [96, 40],
      [2560, 1764],
      [160, 100],
    ]) {
      const x = new Float64Array(n);
      for (let i = 0; i < len; i++) x[i] = rng.normal();
      const f = new RealFft(n);
      const re = new Float64Array(n / 2 + 1);
      const im = new Float64Array(n / 2 + 1);
      f.forward(x.subarray(0, len), re, im);
      const d = naiveDft(x);
      for (let k = 0; k <= n / 2; k++) {
        expect(Math.abs(re[k] - d.re[k])).toBeLessThan(1e-9 * Math.sqrt(n));
        expect(Math.abs(im[k] - d.im[k])).toBeLessThan(1e-9 * Math.sqrt(n));
      }
    }
  });

  it('gives the known spectrum of a cosine and zero-pads short input', () => {
    const n = 32;
    const x = new Float64Array(n);
    for (let i = 0; i < n; i++) x[i] = Math.cos((2 * Math.PI * 3 * i) / n);
    const f = new RealFft(n);
    const re = new Float64Array(17);
    const im = new Float64Array(17);
    f.forward(x, re, im);
    for (let k = 0; k <= 16; k++) {
      expect(re[k]).toBeCloseTo(k === 3 ? 16 : 0, 10);
      expect(im[k]).toBeCloseTo(0, 10);
    }
    f.forward([1, 1], re, im);
    expect(re[0]).toBeCloseTo(2, 12);
    expect(re[16]).toBeCloseTo(0, 12);
    expect(() => new RealFft(28)).toThrow(RangeError);
    expect(() => new RealFft(9)).toThrow(RangeError);
  });
});

describe('CosineTransform (DCT-I)', () => {
  it('matches the direct sum', () => {
    const rng = new Rng(5);
    for (const n of [4, 6, 10, 12, 16, 20, 48, 80, 512, 1280, 1536]) {
      const y = new Float64Array(n + 1);
      for (let i = 0; i <= n; i++) y[i] = rng.normal();
      const out = new Float64Array(n + 1);
      new CosineTransform(n).transform(y, out);
      for (let j = 0; j <= n; j++) {
        let s = 0.5 * (y[0] + (j % 2 ? -1 : 1) * y[n]);
        for (let k = 1; k < n; k++) s += y[k] * Math.cos((Math.PI * j * k) / n);
        expect(Math.abs(out[j] - s)).toBeLessThan(1e-10 * Math.sqrt(n));
      }
    }
  });
});

describe('interpolateSinc', () => {
  it('returns samples exactly at integers and edge values outside', () => {
    const y = Float64Array.from([3, 1, 4, 1, 5, 9, 2, 6]);
    expect(interpolateSinc(y, 8, 4, 30)).toBe(5);
    expect(interpolateSinc(y, 8, -0.5, 30)).toBe(3);
    expect(interpolateSinc(y, 8, 7.5, 30)).toBe(6);
    // Depth 1 (at the edges) is linear interpolation.
    expect(interpolateSinc(y, 8, 0.25, 30)).toBeCloseTo(3 + 0.25 * (1 - 3), 14);
  });

  it('reconstructs a band-limited sine between its samples', () => {
    const n = 400;
    const y = new Float64Array(n);
    const w = 0.05 * Math.PI;
    for (let i = 0; i < n; i++) y[i] = Math.sin(w * i + 0.3);
    for (const x of [150.5, 200.25, 233.9]) {
      // Depth 70 windowed sinc: error well below 1e-3 for a slow sine.
      expect(Math.abs(interpolateSinc(y, n, x, 70) - Math.sin(w * x + 0.3))).toBeLessThan(1e-3);
    }
  });

  it('matches the direct formula with a raised-cosine window (depths 10, 30, 70, 700; clipped at the edges)', () => {
    const rng = new Rng(3);
    const n = 1765;
    const y = new Float64Array(n);
    for (let i = 0; i < n; i++) y[i] = rng.normal();
    const direct = (x: number, maxDepth: number) => {
      const ml = Math.floor(x);
      const D = Math.min(maxDepth, ml + 1, n - 1 - ml);
      let s = 0;
      for (let i = ml + 1 - D; i <= ml + D; i++) {
        const d = x - i;
        const L = i <= ml ? x - (ml + 1 - D) + 1 : ml + D - x + 1;
        s += ((y[i] * Math.sin(Math.PI * d)) / (Math.PI * d)) * 0.5 * (1 + Math.cos((Math.PI * d) / L));
      }
      return s;
    };
    for (const [x, D] of [
      [47.3, 10],
      [882.71, 30],
      [883.5, 70],
      [901.0625, 70],
      [885.2, 700],
      [12.4, 70],
      [1760.9, 70],
    ]) {
      const got = interpolateSinc(y, n, x, D);
      expect(Math.abs(got - direct(x, D))).toBeLessThan(1e-12 * (1 + Math.abs(got)));
    }
  });
});

describe('minimizeBrent', () => {
  it('finds known minima', () => {
    const r = minimizeBrent((x) => (x - 2) ** 2 + 1, 0, 5, 1e-10);
    expect(r.x).toBeCloseTo(2, 7);
    expect(r.fx).toBeCloseTo(1, 12);
    const c = minimizeBrent(Math.cos, 2, 4, 1e-10);
    expect(c.x).toBeCloseTo(Math.PI, 7);
    expect(c.evaluations).toBeLessThan(30);
    // A minimum at the edge of the bracket.
    const e = minimizeBrent((x) => x, 1, 3, 1e-10);
    expect(e.x).toBeLessThan(1 + 1e-6);
  });
});

describe('Bessel I0', () => {
  it('matches tabulated values (A&S table 9.8; scipy.special.i0)', () => {
    const table: [number, number][] = [
      [0, 1],
      [0.5, 1.0634833707413234],
      [1, 1.2660658777520082],
      [3.75, 9.118945860844567],
      [10, 2815.716628466254],
      [20.239208802178716, 54997408.877751365],
    ];
    for (const [x, v] of table) {
      expect(Math.abs(besselI0(x) - v) / v).toBeLessThan(1e-14);
      expect(Math.abs(besselI0AS(x) - v) / v).toBeLessThan(2e-7);
    }
  });
});

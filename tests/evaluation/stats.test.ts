import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import {
  chiSquareIndependence,
  chiSquareSf,
  circularShiftTest,
  contingency,
} from '../../src/evaluation/stats/chi-square.ts';
import { segmentShuffleTest } from '../../src/evaluation/stream-dependency.ts';
import { betaI, studentTCdf, studentTTwoSided } from '../../src/evaluation/stats/incomplete-beta.ts';
import { gammaP, gammaQ } from '../../src/evaluation/stats/incomplete-gamma.ts';
import { logGamma } from '../../src/evaluation/stats/log-gamma.ts';
import { entropy, miSummary, mutualInformation } from '../../src/evaluation/stats/mutual-information.ts';
import { pairedT, welchT } from '../../src/evaluation/stats/welch-t.ts';
import { wilsonInterval } from '../../src/evaluation/stats/wilson.ts';
import { Rng } from '../../src/core/prng.ts';

// scipy values computed once by tests/fixtures/evaluation/make_reference.py.
const ref = JSON.parse(
  readFileSync(new URL('../fixtures/evaluation/scipy-reference.json', import.meta.url), 'utf8'),
);

function rel(a: number, b: number): number {
  return Math.abs(a - b) / Math.max(Math.abs(b), 1e-300);
}

describe('log-gamma and incomplete gamma (algorithms.md 5.2)', () => {
  it('ln Γ matches known values', () => {
    expect(rel(logGamma(0.5), Math.log(Math.sqrt(Math.PI)))).toBeLessThan(1e-14);
    expect(rel(logGamma(10), Math.log(362880))).toBeLessThan(1e-14);
    // scipy.special.gammaln values
    expect(rel(logGamma(171.5), 709.1431630309283)).toBeLessThan(1e-13);
    expect(rel(logGamma(0.1), 2.252712651734206)).toBeLessThan(1e-13);
    expect(rel(logGamma(1e5), 1051287.7089736569)).toBeLessThan(1e-13);
  });
  it('matches the algorithms.md reference values', () => {
    const cases: [number, number, number][] = [
      [0.5, 0.1, 0.345279153981423],
      [1, 1, 0.632120558828558],
      [2.5, 3, 0.693781081586721],
      [10, 5, 0.0318280573062048],
      [10, 15, 0.93014633930059],
      [50, 60, 0.915593318906308],
    ];
    for (const [a, x, p] of cases) expect(rel(gammaP(a, x), p)).toBeLessThan(1e-12);
    expect(rel(gammaQ(0.5, 20), 2.53962858947086e-10)).toBeLessThan(1e-12);
  });
  it('matches scipy gammainc/gammaincc', () => {
    for (const c of ref.gamma) {
      expect(rel(gammaP(c.a, c.x), c.P)).toBeLessThan(1e-12);
      expect(rel(gammaQ(c.a, c.x), c.Q)).toBeLessThan(1e-12);
    }
  });
});

describe('chi-square (algorithms.md 5.1)', () => {
  it('survival function matches the reference values', () => {
    expect(rel(chiSquareSf(3.84, 1), 0.0500435212487052)).toBeLessThan(1e-12);
    expect(rel(chiSquareSf(10.5, 4), 0.0327969899948837)).toBeLessThan(1e-12);
    expect(rel(chiSquareSf(100, 81), 0.0747536335865282)).toBeLessThan(1e-12);
    expect(rel(chiSquareSf(30, 20), 0.0698536606994099)).toBeLessThan(1e-12);
    expect(rel(chiSquareSf(0.5, 3), 0.918891411654676)).toBeLessThan(1e-12);
    for (const c of ref.chi2sf) expect(rel(chiSquareSf(c.x, c.df), c.sf)).toBeLessThan(1e-11);
  });
  it('independence tests match algorithms.md and scipy chi2_contingency', () => {
    const a = chiSquareIndependence([
      [12, 5, 3],
      [4, 15, 6],
      [2, 7, 20],
    ]);
    expect(rel(a.statistic, 31.540613907605586)).toBeLessThan(1e-13);
    expect(a.df).toBe(4);
    expect(rel(a.pValue, 2.3745631496390492e-6)).toBeLessThan(1e-11);
    expect(rel(a.gPValue, 5.916999362043822e-6)).toBeLessThan(1e-10);
    const b = chiSquareIndependence([
      [10, 20],
      [30, 25],
    ]);
    expect(rel(b.pValue, 0.06115089757606777)).toBeLessThan(1e-12);
    for (const c of ref.chiSquareTables) {
      const r = chiSquareIndependence(c.table);
      expect(rel(r.statistic, c.statistic)).toBeLessThan(1e-12);
      expect(r.df).toBe(c.df);
      expect(rel(r.pValue, c.p)).toBeLessThan(1e-9);
      expect(rel(r.gStatistic, c.g)).toBeLessThan(1e-12);
      expect(rel(r.cramersV, c.cramersV)).toBeLessThan(1e-12);
    }
  });
  it('circular-shift test: dependent sequences reject, independent ones do not', () => {
    const rng = new Rng(5);
    const n = 3000;
    const x = new Int32Array(n);
    const y = new Int32Array(n);
    const z = new Int32Array(n);
    // Slow 4-state chains (stays ~20 frames): y copies x with noise, z is independent.
    let sx = 0;
    let sz = 0;
    for (let t = 0; t < n; t++) {
      if (rng.next() < 0.05) sx = (sx + 1) % 4;
      if (rng.next() < 0.05) sz = (sz + 1) % 4;
      x[t] = sx;
      y[t] = rng.next() < 0.7 ? sx : rng.int(4);
      z[t] = sz;
    }
    const dep = circularShiftTest(x, y, 4, 4, rng.fork('a'), 199);
    const ind = circularShiftTest(x, z, 4, 4, rng.fork('b'), 199);
    expect(dep.pValue).toBeLessThan(0.01);
    expect(ind.pValue).toBeGreaterThan(0.01);
    // The naive iid p-value of the independent pair is far too small; the permutation one is not.
    expect(dep.nmi).toBeGreaterThan(ind.nmi);
  });
});

describe('entropy and mutual information (algorithms.md 5.3)', () => {
  it('matches the algorithms.md 3x3 reference', () => {
    const t = [
      [12, 5, 3],
      [4, 15, 6],
      [2, 7, 20],
    ];
    const s = miSummary(t);
    expect(rel(s.mi, 0.19996668943863727)).toBeLessThan(1e-13);
    expect(rel(s.hX, 1.087333739658324)).toBeLessThan(1e-13);
    expect(rel(s.hY, 1.0788506865304455)).toBeLessThan(1e-13);
    expect(rel(s.nmiX, 0.18390553161853818)).toBeLessThan(1e-13);
  });
  it('matches scipy on every fixture table', () => {
    for (const c of ref.chiSquareTables) {
      const s = miSummary(c.table);
      expect(Math.abs(s.mi - c.mi)).toBeLessThan(1e-13);
      expect(rel(s.hX, c.hx)).toBeLessThan(1e-13);
      expect(rel(s.hY, c.hy)).toBeLessThan(1e-13);
      expect(Math.abs(s.nmiX - c.nmi)).toBeLessThan(1e-13);
    }
  });
  it('is 0 for independent and H for identical variables', () => {
    expect(
      mutualInformation([
        [2, 4],
        [3, 6],
      ]),
    ).toBeCloseTo(0, 14);
    const s = miSummary([
      [5, 0, 0],
      [0, 7, 0],
      [0, 0, 9],
    ]);
    expect(s.nmiX).toBeCloseTo(1, 14);
    expect(entropy([1, 1, 1, 1])).toBeCloseTo(Math.log(4), 14);
  });
});

describe('incomplete beta, t distribution, Welch t (algorithms.md 5.5)', () => {
  it('incomplete beta matches the reference values and scipy', () => {
    expect(rel(betaI(0.5, 0.5, 0.3), 0.369010119565545)).toBeLessThan(1e-12);
    expect(rel(betaI(2, 3, 0.4), 0.5248)).toBeLessThan(1e-12);
    expect(rel(betaI(5, 0.5, 0.9), 0.316642915020012)).toBeLessThan(1e-12);
    expect(rel(betaI(10, 10, 0.5), 0.5)).toBeLessThan(1e-12);
    expect(rel(betaI(1.5, 0.5, 0.2), 0.040519326353834)).toBeLessThan(1e-12);
    for (const c of ref.beta) expect(Math.abs(betaI(c.a, c.b, c.x) - c.I)).toBeLessThan(1e-13);
  });
  it('t CDF matches', () => {
    expect(rel(studentTCdf(2, 5), 0.949030260585071)).toBeLessThan(1e-12);
    expect(rel(studentTCdf(1, 1), 0.75)).toBeLessThan(1e-12);
    expect(rel(studentTCdf(-1.5, 10.5), 0.0815343789592223)).toBeLessThan(1e-12);
    expect(rel(studentTCdf(3.2, 27.3), 0.998264824832042)).toBeLessThan(1e-12);
    expect(rel(studentTTwoSided(2.228, 10), 0.0500117718171113)).toBeLessThan(1e-12);
    for (const c of ref.tCdf) expect(Math.abs(studentTCdf(c.t, c.df) - c.cdf)).toBeLessThan(1e-13);
  });
  it('Welch t matches the two algorithms.md cases and scipy', () => {
    const w1 = welchT(
      [27.5, 21.0, 19.0, 23.6, 17.0, 17.9, 16.9, 20.1, 21.9, 22.6, 23.1, 19.6, 19.0, 21.7, 21.4],
      [27.1, 22.0, 20.8, 23.4, 23.4, 23.5, 25.8, 22.0, 24.8, 20.2, 21.9, 22.1, 22.9, 20.5, 24.4],
    );
    expect(rel(w1.t, -2.455356398286006)).toBeLessThan(1e-12);
    expect(rel(w1.df, 24.988529290231416)).toBeLessThan(1e-12);
    expect(rel(w1.pValue, 0.021378001462866992)).toBeLessThan(1e-11);
    const w2 = welchT([0.12, 0.08, 0.15, 0.11, 0.09, 0.14, 0.1], [0.21, 0.18, 0.25, 0.19, 0.3, 0.22]);
    expect(rel(w2.t, -5.479337780164243)).toBeLessThan(1e-12);
    expect(rel(w2.df, 7.765765426703236)).toBeLessThan(1e-12);
    expect(rel(w2.pValue, 0.0006511397686139994)).toBeLessThan(1e-10);
    for (const c of ref.welch) {
      const r = welchT(c.x, c.y);
      expect(rel(r.t, c.t)).toBeLessThan(1e-11);
      expect(rel(r.df, c.df)).toBeLessThan(1e-11);
      expect(rel(r.pValue, c.p)).toBeLessThan(1e-10);
    }
    const p = pairedT(ref.paired.x, ref.paired.y);
    expect(rel(p.t, ref.paired.t)).toBeLessThan(1e-11);
    expect(rel(p.pValue, ref.paired.p)).toBeLessThan(1e-10);
  });
});

describe('Wilson interval (algorithms.md 5.4)', () => {
  it('matches the reference values and scipy binomtest', () => {
    const expectCi = (k: number, n: number, lo: number, hi: number) => {
      const [a, b] = wilsonInterval(k, n);
      expect(Math.abs(a - lo)).toBeLessThan(1e-14);
      expect(Math.abs(b - hi)).toBeLessThan(1e-14);
    };
    expectCi(7, 10, 0.39677814746114526, 0.892208732593699);
    expectCi(0, 20, 0, 0.16112515805281935);
    expectCi(20, 20, 0.8388748419471808, 1);
    expectCi(45, 60, 0.6276792992295218, 0.8422347746994333);
    expectCi(512, 1000, 0.48103255440609083, 0.5428756033902556);
    for (const c of ref.wilson) expectCi(c.k, c.n, c.lo, c.hi);
  });
});

describe('segment-shuffle test (pooled realizations)', () => {
  // Each realization: two 4-state forward chains that start in state 0 at the segment start.
  function make(coupled: boolean, seed: number) {
    const rng = new Rng(seed);
    const xs: Int32Array[] = [];
    const ys: Int32Array[] = [];
    for (let r = 0; r < 80; r++) {
      const n = 15 + rng.int(15);
      const x = new Int32Array(n);
      const y = new Int32Array(n);
      for (let t = 1; t < n; t++) {
        x[t] = rng.next() < 0.2 ? (x[t - 1] + 1) % 4 : x[t - 1];
        y[t] = coupled && rng.next() < 0.8 ? x[t] : rng.next() < 0.2 ? (y[t - 1] + 1) % 4 : y[t - 1];
      }
      xs.push(x);
      ys.push(y);
    }
    const cat = (a: Int32Array[]) => {
      const out = new Int32Array(a.reduce((s, v) => s + v.length, 0));
      let o = 0;
      for (const v of a) {
        out.set(v, o);
        o += v.length;
      }
      return out;
    };
    return { xs, ys, x: cat(xs), y: cat(ys) };
  }
  it('does not flag independent chains that share only the segment start; flags coupled ones', () => {
    const ind = make(false, 1);
    // Pooled, the independent chains look dependent to the chi-square and the circular shift...
    expect(chiSquareIndependence(contingency(ind.x, ind.y, 4, 4)).pValue).toBeLessThan(1e-3);
    expect(circularShiftTest(ind.x, ind.y, 4, 4, new Rng(2), 199, 125).pValue).toBeLessThan(0.01);
    // ...but not to the segment shuffle.
    expect(segmentShuffleTest(ind.xs, ind.ys, 4, 4, new Rng(3), 199)).toBeGreaterThan(0.05);
    const dep = make(true, 4);
    expect(segmentShuffleTest(dep.xs, dep.ys, 4, 4, new Rng(5), 199)).toBeLessThan(0.01);
  });
});

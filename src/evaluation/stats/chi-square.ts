import { gammaQ } from './incomplete-gamma.ts';
import { entropy, mutualInformation } from './mutual-information.ts';
import type { Rng } from '../../core/prng.ts';
import { FPS } from '../../core/streams.ts';

/** Upper tail of the chi-square distribution: Q(df/2, x/2) (../shared/algorithms.md 5.1). */
export function chiSquareSf(x: number, df: number): number {
  if (df <= 0) return x > 0 ? 0 : 1;
  if (x <= 0) return 1;
  return gammaQ(df / 2, x / 2);
}

export interface ChiSquareResult {
  /** Pearson X^2 (no Yates correction). */
  statistic: number;
  df: number;
  pValue: number;
  /** G = 2 n I (nats), same reference distribution. */
  gStatistic: number;
  gPValue: number;
  /** sqrt(X^2 / (n (min(r', c') - 1))); 0 when the reduced table has one row or column. */
  cramersV: number;
  n: number;
  /** Rows and columns left after dropping all-zero ones. */
  rows: number;
  cols: number;
  /** Fraction of cells with expected count >= 5 (Cochran's rule wants >= 0.8). */
  fractionExpectedAtLeast5: number;
}

/** A contingency table as rows of counts. */
export type Table = number[][];

/** Removes all-zero rows and columns (algorithms.md 5.1). */
function reduceTable(table: Table): Table {
  const nc = table[0]?.length ?? 0;
  const colSum = new Array<number>(nc).fill(0);
  for (const row of table) for (let j = 0; j < nc; j++) colSum[j] += row[j];
  const keepCols = colSum.flatMap((s, j) => (s > 0 ? [j] : []));
  return table.filter((row) => row.some((v) => v > 0)).map((row) => keepCols.map((j) => row[j]));
}

/** Pearson chi-square test of independence on an r x c table of counts. */
export function chiSquareIndependence(table: Table): ChiSquareResult {
  const t = reduceTable(table);
  const r = t.length;
  const c = t[0]?.length ?? 0;
  const rowSum = t.map((row) => row.reduce((a, b) => a + b, 0));
  const colSum = new Array<number>(c).fill(0);
  for (const row of t) for (let j = 0; j < c; j++) colSum[j] += row[j];
  const n = rowSum.reduce((a, b) => a + b, 0);
  let x2 = 0;
  let g = 0;
  let big = 0;
  for (let i = 0; i < r; i++) {
    for (let j = 0; j < c; j++) {
      const e = (rowSum[i] * colSum[j]) / n;
      const o = t[i][j];
      x2 += ((o - e) * (o - e)) / e;
      if (o > 0) g += 2 * o * Math.log(o / e);
      if (e >= 5) big++;
    }
  }
  const df = Math.max(0, (r - 1) * (c - 1));
  const k = Math.min(r, c) - 1;
  return {
    statistic: x2,
    df,
    pValue: chiSquareSf(x2, df),
    gStatistic: g,
    gPValue: chiSquareSf(g, df),
    cramersV: k > 0 && n > 0 ? Math.sqrt(x2 / (n * k)) : 0,
    n,
    rows: r,
    cols: c,
    fractionExpectedAtLeast5: r * c > 0 ? big / (r * c) : 0,
  };
}

/** Contingency table of two aligned integer label sequences with nx and ny categories. */
export function contingency(x: ArrayLike<number>, y: ArrayLike<number>, nx: number, ny: number): Table {
  const t: Table = Array.from({ length: nx }, () => new Array<number>(ny).fill(0));
  for (let i = 0; i < x.length; i++) t[x[i]][y[i]]++;
  return t;
}

export interface PermutationResult {
  /** Observed X^2 and NMI I(X;Y)/H(X). */
  statistic: number;
  nmi: number;
  /** (1 + #{X^2_perm >= X^2_obs}) / (1 + nPerm). */
  pValue: number;
  /** Mean NMI under the circular-shift null: the plug-in bias plus any slow shared drift. */
  nullMeanNmi: number;
  nPerm: number;
}

/**
 * Circular-shift permutation test (algorithms.md 5.1): Y is shifted by a random lag of at least
 * `minLag` frames (and at most n - minLag), which keeps each sequence's autocorrelation and breaks
 * the alignment. Returns NaN p when the sequence is too short to shift by minLag.
 */
export function circularShiftTest(
  x: ArrayLike<number>,
  y: ArrayLike<number>,
  nx: number,
  ny: number,
  rng: Rng,
  nPerm = 999,
  minLag = FPS,
): PermutationResult {
  const n = x.length;
  const obs = chiSquareIndependence(contingency(x, y, nx, ny));
  const obsNmi = normalizedMi(contingency(x, y, nx, ny));
  if (n < 2 * minLag + 1) {
    return { statistic: obs.statistic, nmi: obsNmi, pValue: Number.NaN, nullMeanNmi: Number.NaN, nPerm: 0 };
  }
  let ge = 0;
  let nullNmi = 0;
  const shifted = new Int32Array(n);
  for (let k = 0; k < nPerm; k++) {
    const lag = minLag + rng.int(n - 2 * minLag + 1);
    for (let i = 0; i < n; i++) shifted[i] = y[(i + lag) % n];
    const t = contingency(x, shifted, nx, ny);
    if (chiSquareIndependence(t).statistic >= obs.statistic - 1e-9 * Math.abs(obs.statistic)) ge++;
    nullNmi += normalizedMi(t);
  }
  return {
    statistic: obs.statistic,
    nmi: obsNmi,
    pValue: (1 + ge) / (1 + nPerm),
    nullMeanNmi: nullNmi / nPerm,
    nPerm,
  };
}

/** I(X;Y)/H(X) of a table with X on the rows (algorithms.md 5.3); 0 when H(X) = 0. */
export function normalizedMi(table: Table): number {
  const h = entropy(table.map((row) => row.reduce((a, b) => a + b, 0)));
  return h > 0 ? mutualInformation(table) / h : 0;
}

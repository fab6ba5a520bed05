import { studentTTwoSided } from './incomplete-beta.ts';

/** Welch's unequal-variance t-test and the paired t-test (../shared/algorithms.md 5.5). */
export interface TTestResult {
  t: number;
  df: number;
  /** Two-sided p-value. */
  pValue: number;
  meanDifference: number;
}

function meanVar(x: ArrayLike<number>): [number, number] {
  const n = x.length;
  let m = 0;
  for (let i = 0; i < n; i++) m += x[i];
  m /= n;
  let v = 0;
  for (let i = 0; i < n; i++) v += (x[i] - m) * (x[i] - m);
  return [m, n > 1 ? v / (n - 1) : Number.NaN];
}

export function welchT(x: ArrayLike<number>, y: ArrayLike<number>): TTestResult {
  const [m1, s1] = meanVar(x);
  const [m2, s2] = meanVar(y);
  const v1 = s1 / x.length;
  const v2 = s2 / y.length;
  const t = (m1 - m2) / Math.sqrt(v1 + v2);
  const df = (v1 + v2) ** 2 / ((v1 * v1) / (x.length - 1) + (v2 * v2) / (y.length - 1));
  return {
    t,
    df,
    pValue: Number.isFinite(df) ? studentTTwoSided(t, df) : Number.NaN,
    meanDifference: m1 - m2,
  };
}

/** Paired t-test of x - y (same episodes under two models). */
export function pairedT(x: ArrayLike<number>, y: ArrayLike<number>): TTestResult {
  const d = Array.from({ length: x.length }, (_, i) => x[i] - y[i]);
  const [m, s] = meanVar(d);
  const t = m / Math.sqrt(s / d.length);
  const df = d.length - 1;
  return { t, df, pValue: df > 0 && s > 0 ? studentTTwoSided(t, df) : Number.NaN, meanDifference: m };
}

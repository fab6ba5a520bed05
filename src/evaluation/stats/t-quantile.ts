import { studentTCdf } from './incomplete-beta.ts';

/**
 * Student t quantile (inverse CDF) for df > 0, by bracketing and bisection on the t CDF
 * (../shared/algorithms.md 5.5); used for t-based confidence intervals of means.
 */
export function studentTQuantile(p: number, df: number): number {
  if (!(p > 0 && p < 1) || !(df > 0))
    throw new RangeError(`t quantile needs 0 < p < 1 and df > 0 (p=${p}, df=${df})`);
  if (p === 0.5) return 0;
  if (p < 0.5) return -studentTQuantile(1 - p, df);
  let lo = 0;
  let hi = 1;
  while (studentTCdf(hi, df) < p) {
    lo = hi;
    hi *= 2;
    if (hi > 1e300) return Number.POSITIVE_INFINITY;
  }
  for (let i = 0; i < 200; i++) {
    const mid = 0.5 * (lo + hi);
    if (studentTCdf(mid, df) < p) lo = mid;
    else hi = mid;
    if (hi - lo <= 1e-15 * Math.max(1, hi)) break;
  }
  return 0.5 * (lo + hi);
}

/** Mean and two-sided t confidence interval (default 95%) of a sample. */
export function meanConfidenceInterval(
  x: ArrayLike<number>,
  level = 0.95,
): { n: number; mean: number; sd: number; lo: number; hi: number } {
  const n = x.length;
  let m = 0;
  for (let i = 0; i < n; i++) m += x[i];
  m = n > 0 ? m / n : Number.NaN;
  let v = 0;
  for (let i = 0; i < n; i++) v += (x[i] - m) ** 2;
  const sd = n > 1 ? Math.sqrt(v / (n - 1)) : Number.NaN;
  if (n < 2) return { n, mean: m, sd, lo: Number.NaN, hi: Number.NaN };
  const h = studentTQuantile(0.5 + level / 2, n - 1) * (sd / Math.sqrt(n));
  return { n, mean: m, sd, lo: m - h, hi: m + h };
}

import { logGamma } from './log-gamma.ts';

/**
 * Exact binomial test (the perceptual study's pairwise preferences). Two-sided p-value as scipy's
 * `binomtest(k, n, p).pvalue`: the probability of every outcome at most as likely as the observed one
 * (with scipy's relative tolerance 1e-7 on ties).
 */
function binomialLogPmf(i: number, n: number, p: number): number {
  if (p === 0) return i === 0 ? 0 : Number.NEGATIVE_INFINITY;
  if (p === 1) return i === n ? 0 : Number.NEGATIVE_INFINITY;
  return logGamma(n + 1) - logGamma(i + 1) - logGamma(n - i + 1) + i * Math.log(p) + (n - i) * Math.log1p(-p);
}

export function binomialTestTwoSided(k: number, n: number, p = 0.5): number {
  if (!Number.isInteger(n) || n < 1 || !Number.isInteger(k) || k < 0 || k > n || !(p >= 0 && p <= 1)) {
    throw new RangeError(
      `binomial test needs integers 0 <= k <= n, n >= 1, 0 <= p <= 1 (k=${k}, n=${n}, p=${p})`,
    );
  }
  if (k === p * n) return 1;
  const lim = binomialLogPmf(k, n, p) + Math.log1p(1e-7);
  let s = 0;
  for (let i = 0; i <= n; i++) {
    const l = binomialLogPmf(i, n, p);
    if (l <= lim) s += Math.exp(l);
  }
  return Math.min(1, s);
}

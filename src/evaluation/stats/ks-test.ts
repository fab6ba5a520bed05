/**
 * Two-sample Kolmogorov-Smirnov test: D = sup |F1(x) - F2(x)| of the empirical CDFs, and the
 * asymptotic p-value Q_KS(lambda), lambda = (sqrt(Ne) + 0.12 + 0.11 / sqrt(Ne)) D, Ne = n1 n2 / (n1 + n2)
 * (Press et al., Numerical Recipes, 3rd ed., section 14.3.3), with
 * Q_KS(l) = 2 sum_{j>=1} (-1)^{j-1} exp(-2 j^2 l^2).
 */

export interface KsResult {
  d: number;
  p: number;
  n1: number;
  n2: number;
}

export function kolmogorovQ(lambda: number): number {
  if (lambda < 1e-3) return 1;
  let sum = 0;
  let sign = 1;
  for (let j = 1; j <= 100; j++) {
    const term = sign * Math.exp(-2 * j * j * lambda * lambda);
    sum += term;
    if (Math.abs(term) < 1e-12) break;
    sign = -sign;
  }
  return Math.min(1, Math.max(0, 2 * sum));
}

export function ksTwoSample(a: readonly number[], b: readonly number[]): KsResult {
  const x = [...a].sort((p, q) => p - q);
  const y = [...b].sort((p, q) => p - q);
  const n1 = x.length;
  const n2 = y.length;
  if (n1 === 0 || n2 === 0) return { d: Number.NaN, p: Number.NaN, n1, n2 };
  let i = 0;
  let j = 0;
  let d = 0;
  while (i < n1 && j < n2) {
    const v = Math.min(x[i], y[j]);
    while (i < n1 && x[i] <= v) i++;
    while (j < n2 && y[j] <= v) j++;
    d = Math.max(d, Math.abs(i / n1 - j / n2));
  }
  const ne = (n1 * n2) / (n1 + n2);
  const sq = Math.sqrt(ne);
  return { d, p: kolmogorovQ((sq + 0.12 + 0.11 / sq) * d), n1, n2 };
}

/**
 * Plug-in entropies and mutual information in nats (../shared/algorithms.md 5.3).
 * NMI = I(X;Y)/H(X) is asymmetric: the fraction of X's (row) uncertainty removed by Y.
 */
export function entropy(counts: ArrayLike<number>): number {
  let n = 0;
  for (let i = 0; i < counts.length; i++) n += counts[i];
  if (n <= 0) return 0;
  let h = 0;
  for (let i = 0; i < counts.length; i++) {
    const p = counts[i] / n;
    if (p > 0) h -= p * Math.log(p);
  }
  return h;
}

/** I(X;Y) of a contingency table (rows = X, columns = Y). */
export function mutualInformation(table: number[][]): number {
  const r = table.length;
  const c = table[0]?.length ?? 0;
  const row = new Array<number>(r).fill(0);
  const col = new Array<number>(c).fill(0);
  let n = 0;
  for (let i = 0; i < r; i++) {
    for (let j = 0; j < c; j++) {
      row[i] += table[i][j];
      col[j] += table[i][j];
      n += table[i][j];
    }
  }
  if (n <= 0) return 0;
  let mi = 0;
  for (let i = 0; i < r; i++) {
    for (let j = 0; j < c; j++) {
      const o = table[i][j];
      if (o > 0) mi += (o / n) * Math.log((o * n) / (row[i] * col[j]));
    }
  }
  return Math.max(0, mi);
}

export interface MiSummary {
  mi: number;
  hX: number;
  hY: number;
  /** I / H(X) and I / H(Y). */
  nmiX: number;
  nmiY: number;
  /** Miller-Madow bias of the plug-in MI, (r'-1)(c'-1)/(2n) nats. */
  millerMadowBias: number;
}

export function miSummary(table: number[][]): MiSummary {
  const rowCounts = table.map((r) => r.reduce((a, b) => a + b, 0));
  const colCounts = (table[0] ?? []).map((_, j) => table.reduce((a, r) => a + r[j], 0));
  const n = rowCounts.reduce((a, b) => a + b, 0);
  const mi = mutualInformation(table);
  const hX = entropy(rowCounts);
  const hY = entropy(colCounts);
  const rr = rowCounts.filter((v) => v > 0).length;
  const cc = colCounts.filter((v) => v > 0).length;
  return {
    mi,
    hX,
    hY,
    nmiX: hX > 0 ? mi / hX : 0,
    nmiY: hY > 0 ? mi / hY : 0,
    millerMadowBias: n > 0 ? ((rr - 1) * (cc - 1)) / (2 * n) : 0,
  };
}

/**
 * Centred moving average over `half` frames each side, the window shrinking at the ends (prefix sums,
 * O(n)): zero phase, so timing is kept. Used for the laughter check's level trend and the shoulder rules.
 */
export function centredMovingAverage(x: ArrayLike<number>, half: number): Float64Array {
  const n = x.length;
  const prefix = new Float64Array(n + 1);
  for (let i = 0; i < n; i++) prefix[i + 1] = prefix[i] + x[i];
  const out = new Float64Array(n);
  for (let i = 0; i < n; i++) {
    const a = Math.max(0, i - half);
    const b = Math.min(n, i + half + 1);
    out[i] = (prefix[b] - prefix[a]) / (b - a);
  }
  return out;
}

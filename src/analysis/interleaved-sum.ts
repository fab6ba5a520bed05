/**
 * Sum of x[from..to] (both included) in four interleaved partial sums, added as (s0 + s1) + (s2 + s3):
 * independent additions instead of one serial chain, and the one summation order the frame means of
 * the pitch and intensity analyses use (so the offline, block and parallel paths agree bit for bit).
 */
export function interleavedSum(x: Float64Array, from: number, to: number): number {
  let s0 = 0;
  let s1 = 0;
  let s2 = 0;
  let s3 = 0;
  let i = from;
  for (; i + 3 <= to; i += 4) {
    s0 += x[i];
    s1 += x[i + 1];
    s2 += x[i + 2];
    s3 += x[i + 3];
  }
  for (; i <= to; i++) s0 += x[i];
  return s0 + s1 + (s2 + s3);
}

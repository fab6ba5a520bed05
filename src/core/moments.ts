/** The sum of squared deviations from the mean of x[0 .. n) (n * the population variance). */
export function centredSumOfSquares(x: ArrayLike<number>, n = x.length): number {
  let m = 0;
  for (let i = 0; i < n; i++) m += x[i];
  m /= n;
  let s = 0;
  for (let i = 0; i < n; i++) s += (x[i] - m) ** 2;
  return s;
}

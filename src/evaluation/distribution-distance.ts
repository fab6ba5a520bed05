/**
 * 1-D Wasserstein-1 distance between two empirical distributions: the integral of |F_a - F_b|,
 * exactly as scipy.stats.wasserstein_distance with equal weights.
 */
export function wasserstein1(a: ArrayLike<number>, b: ArrayLike<number>): number {
  const na = a.length;
  const nb = b.length;
  if (na === 0 || nb === 0) return Number.NaN;
  const x = Float64Array.from(a).sort();
  const y = Float64Array.from(b).sort();
  let i = 0;
  let j = 0;
  let prev = Math.min(x[0], y[0]);
  let d = 0;
  while (i < na || j < nb) {
    const next = j >= nb || (i < na && x[i] <= y[j]) ? x[i] : y[j];
    d += Math.abs(i / na - j / nb) * (next - prev);
    prev = next;
    while (i < na && x[i] === next) i++;
    while (j < nb && y[j] === next) j++;
  }
  return d;
}

/** First and second differences scaled to units/s and units/s^2. */
export function derivatives(
  x: ArrayLike<number>,
  fps: number,
): { velocity: Float64Array; acceleration: Float64Array } {
  const n = x.length;
  const velocity = new Float64Array(Math.max(0, n - 1));
  for (let i = 0; i + 1 < n; i++) velocity[i] = (x[i + 1] - x[i]) * fps;
  const acceleration = new Float64Array(Math.max(0, n - 2));
  for (let i = 0; i + 2 < n; i++) acceleration[i] = (x[i + 2] - 2 * x[i + 1] + x[i]) * fps * fps;
  return { velocity, acceleration };
}

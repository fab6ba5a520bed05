/**
 * Posture / shake decomposition of a motion stream. The Loop HMM of the paper models a shaking signal
 * whose range its interval Gaussians partition; pooled over a generator's segments, the raw angles are
 * dominated by slow posture offsets (leaning back, drifting head) that differ between episodes, and a
 * chain fitted to them learns to sit in the state nearest each segment's offset instead of looping.
 * So the models see the shake: the stream minus its low-pass posture (a centred moving average over
 * POSTURE_WINDOW = 0.8 s applied twice; first zero at 1.25 Hz, so laughter shakes at 1.3-5 Hz stay in the shake);
 * each generator also stores its mean posture per stream, and synthesis adds a smoothed posture track.
 */
export const POSTURE_WINDOW = 101;

/** Centred moving average over `window` (odd) frames, the signal extended by its edge values (O(n)). */
export function movingAverage(y: ArrayLike<number>, window = POSTURE_WINDOW): Float64Array {
  const n = y.length;
  const out = new Float64Array(n);
  if (n === 0) return out;
  const half = Math.floor(window / 2);
  const w = 2 * half + 1;
  // Running sum over the edge-extended signal x[k] = y[clamp(k, 0, n-1)].
  let sum = 0;
  for (let k = -half; k <= half; k++) sum += y[Math.min(n - 1, Math.max(0, k))];
  for (let t = 0; t < n; t++) {
    out[t] = sum / w;
    sum += y[Math.min(n - 1, t + half + 1)] - y[Math.max(0, t - half)];
  }
  return out;
}

/**
 * The posture low-pass: the moving average applied twice (a triangular window of 2 * window - 1 frames),
 * whose sidelobes are the square of the boxcar's, so a 3 Hz shake leaks ~2 % into the posture, not 13 %.
 */
export function postureLowPass(y: ArrayLike<number>, window = POSTURE_WINDOW): Float64Array {
  return movingAverage(movingAverage(y, window), window);
}

/** y = posture + shake. */
export function splitPosture(
  y: ArrayLike<number>,
  window = POSTURE_WINDOW,
): { posture: Float64Array; shake: Float64Array } {
  const posture = postureLowPass(y, window);
  const shake = new Float64Array(y.length);
  for (let t = 0; t < y.length; t++) shake[t] = y[t] - posture[t];
  return { posture, shake };
}

/**
 * Posture / shake decomposition of a motion stream. The Loop HMM of the paper models a shaking signal
 * whose range its interval Gaussians partition; pooled over a generator's segments, the raw angles are
 * dominated by slow posture offsets (leaning back, drifting head) that differ between episodes, and a
 * chain fitted to them learns to sit in the state nearest each segment's offset instead of looping.
 * So the models see the shake: the stream minus its low-pass posture; each generator also stores its mean
 * posture per stream (restart bundles) or sway chains model the posture band (carried bundles).
 *
 * Two low-passes:
 * - the posture window (POSTURE_WINDOW = 0.8 s, a centred moving average applied twice): first zero at
 *   1.25 Hz, but it keeps only about half of a 0.5 Hz movement and 5 % of a 1 Hz one, so the body's slower
 *   movements (a lean building up over half a second, a rocking at 1 Hz) pass into the shake as long
 *   one-sided excursions;
 * - a zero-phase Butterworth low-pass (postureSplit.lowPassHz, 4th order run forward and backward): flat
 *   to its cutoff and steep after it (-6 dB at the cutoff, about -50 dB an octave above), so at 2.2 Hz the
 *   posture band holds the lean and the rocking and the shake holds the laugh pulses alone.
 */
import { FPS } from '../core/streams.ts';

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

/** Butterworth 4th order as two biquads: their quality factors (1 / (2 cos(pi (2k + 1) / 8))). */
const BUTTER4_Q = [0.541196100146197, 1.3065629648763766];

/** One low-pass biquad (bilinear transform, prewarped: the RBJ cookbook form), started at steady state. */
function biquadLowPass(x: Float64Array, cutoffHz: number, fps: number, q: number): void {
  const w0 = (2 * Math.PI * cutoffHz) / fps;
  const cos = Math.cos(w0);
  const alpha = Math.sin(w0) / (2 * q);
  const a0 = 1 + alpha;
  const b0 = (1 - cos) / 2 / a0;
  const b1 = (1 - cos) / a0;
  const a1 = (-2 * cos) / a0;
  const a2 = (1 - alpha) / a0;
  // Unit gain at DC: starting every delay at x[0] is the steady state of a constant input.
  let x1 = x[0];
  let x2 = x[0];
  let y1 = x[0];
  let y2 = x[0];
  for (let i = 0; i < x.length; i++) {
    const y = b0 * x[i] + b1 * x1 + b0 * x2 - a1 * y1 - a2 * y2;
    x2 = x1;
    x1 = x[i];
    y2 = y1;
    y1 = y;
    x[i] = y;
  }
}

/**
 * Zero-phase Butterworth low-pass (4th order, forward then backward, so |H|^2 and no delay). The signal is
 * extended at each end by its odd reflection (2 y_0 - y_k) over up to one second, so the ends see no step.
 */
export function butterworthLowPass(y: ArrayLike<number>, cutoffHz: number, fps: number): Float64Array {
  const n = y.length;
  if (n < 2) return Float64Array.from(y);
  const pad = Math.min(n - 1, Math.round(fps));
  const x = new Float64Array(n + 2 * pad);
  for (let i = 0; i < pad; i++) {
    x[pad - 1 - i] = 2 * y[0] - y[i + 1];
    x[pad + n + i] = 2 * y[n - 1] - y[n - 2 - i];
  }
  for (let i = 0; i < n; i++) x[pad + i] = y[i];
  for (const q of BUTTER4_Q) biquadLowPass(x, cutoffHz, fps, q);
  x.reverse();
  for (const q of BUTTER4_Q) biquadLowPass(x, cutoffHz, fps, q);
  x.reverse();
  return x.slice(pad, pad + n);
}

/** How a bundle splits posture from shake: the posture window, or a Butterworth cutoff when given. */
export interface PostureSplit {
  window: number;
  /** Zero-phase Butterworth cutoff (Hz); absent: the posture window's moving averages. */
  lowPassHz?: number;
  fps?: number;
}

/** y = posture + shake. */
export function splitPosture(
  y: ArrayLike<number>,
  split: PostureSplit | number = POSTURE_WINDOW,
): { posture: Float64Array; shake: Float64Array } {
  const s = typeof split === 'number' ? { window: split } : split;
  const posture =
    s.lowPassHz !== undefined
      ? butterworthLowPass(y, s.lowPassHz, s.fps ?? FPS)
      : postureLowPass(y, s.window);
  const shake = new Float64Array(y.length);
  for (let t = 0; t < y.length; t++) shake[t] = y[t] - posture[t];
  return { posture, shake };
}

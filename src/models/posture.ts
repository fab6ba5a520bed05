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
import { butter4PairKernel } from './wasm/sampler-kernels.ts';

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

/** A low-pass biquad's coefficients (bilinear transform, prewarped: the RBJ cookbook form); b2 = b0. */
function biquadCoefficients(cutoffHz: number, fps: number, q: number): [number, number, number, number] {
  const w0 = (2 * Math.PI * cutoffHz) / fps;
  const cos = Math.cos(w0);
  const alpha = Math.sin(w0) / (2 * q);
  const a0 = 1 + alpha;
  return [(1 - cos) / 2 / a0, (1 - cos) / a0, (-2 * cos) / a0, (1 - alpha) / a0];
}

/**
 * The two biquads in cascade (coefficients [b0, b1, a1, a2] of each section, b2 = b0) over len frames of
 * two signals interleaved in x (frame i of the first at 2i, of the second at 2i + 1), from frame `from`
 * by `step` (+1 forward, -1 backward), in place, each section started at the steady state of its first
 * input (unit gain at DC: every delay at that value). The four recurrences (two sections, two signals)
 * run in one loop so that the processor overlaps them; each sees the same operations in the same order
 * as one section's pass over one signal after another's. The sampler kernel's butter4Pair is the same
 * arithmetic in f64x2 lanes.
 */
function butter4Pass(x: Float64Array, from: number, step: number, len: number, c: Float64Array): void {
  const p0 = c[0];
  const p1 = c[1];
  const pa1 = c[2];
  const pa2 = c[3];
  const q0 = c[4];
  const q1 = c[5];
  const qa1 = c[6];
  const qa2 = c[7];
  const u = x[2 * from];
  const v = x[2 * from + 1];
  // Frame `from`: section one at its steady state, then section two at the steady state of its output.
  const ua = p0 * u + p1 * u + p0 * u - pa1 * u - pa2 * u;
  const va = p0 * v + p1 * v + p0 * v - pa1 * v - pa2 * v;
  x[2 * from] = q0 * ua + q1 * ua + q0 * ua - qa1 * ua - qa2 * ua;
  x[2 * from + 1] = q0 * va + q1 * va + q0 * va - qa1 * va - qa2 * va;
  let ax1 = u;
  let ax2 = u;
  let ay1 = ua;
  let ay2 = u;
  let az1 = x[2 * from];
  let az2 = ua;
  let bx1 = v;
  let bx2 = v;
  let by1 = va;
  let by2 = v;
  let bz1 = x[2 * from + 1];
  let bz2 = va;
  // Section two's input delays are section one's outputs.
  let aw1 = ua;
  let aw2 = ua;
  let bw1 = va;
  let bw2 = va;
  for (let k = 1, i = 2 * (from + step); k < len; k++, i += 2 * step) {
    const xi = x[i];
    const ya = p0 * xi + p1 * ax1 + p0 * ax2 - pa1 * ay1 - pa2 * ay2;
    ax2 = ax1;
    ax1 = xi;
    ay2 = ay1;
    ay1 = ya;
    const za = q0 * ya + q1 * aw1 + q0 * aw2 - qa1 * az1 - qa2 * az2;
    aw2 = aw1;
    aw1 = ya;
    az2 = az1;
    az1 = za;
    x[i] = za;
    const xj = x[i + 1];
    const yb = p0 * xj + p1 * bx1 + p0 * bx2 - pa1 * by1 - pa2 * by2;
    bx2 = bx1;
    bx1 = xj;
    by2 = by1;
    by1 = yb;
    const zb = q0 * yb + q1 * bw1 + q0 * bw2 - qa1 * bz1 - qa2 * bz2;
    bw2 = bw1;
    bw1 = yb;
    bz2 = bz1;
    bz1 = zb;
    x[i + 1] = zb;
  }
}

// The interleaved padded pair of butterworthLowPass2 (synchronous, so one per realm), grown on demand.
let padded = new Float64Array(0);

/**
 * y (n >= 2 frames) about y_0, extended at each end by its odd reflection over `pad` frames, into lane
 * `lane` (0 or 1) of the interleaved x.
 */
function padAbout(y: ArrayLike<number>, pad: number, x: Float64Array, lane: number): void {
  const n = y.length;
  // Filtered about y_0, so that a constant comes out exact (the biquads' sums of it would round).
  const y0 = y[0];
  for (let i = 0; i < pad; i++) {
    x[2 * (pad - 1 - i) + lane] = y0 - y[i + 1];
    x[2 * (pad + n + i) + lane] = 2 * y[n - 1] - y[n - 2 - i] - y0;
  }
  for (let i = 0; i < n; i++) x[2 * (pad + i) + lane] = y[i] - y0;
}

/** out[i] = lane `lane` of frame pad + i, + y_0 (+ add[i]). */
function unpad(
  x: Float64Array,
  lane: number,
  pad: number,
  y0: number,
  out: Float64Array,
  add: ArrayLike<number> | null,
): void {
  for (let i = 0; i < out.length; i++) {
    const v = x[2 * (pad + i) + lane] + y0;
    out[i] = add ? v + add[i] : v;
  }
}

/**
 * Zero-phase Butterworth low-pass (4th order, forward then backward, so |H|^2 and no delay) of two
 * signals of one length at once (the cost of one: the filter is latency-bound). Each is extended at
 * each end by its odd reflection (2 y_0 - y_k) over up to one second, so the ends see no step. Into
 * outA / outB (which may be the inputs themselves); with addA / addB, the low-passed signal plus it.
 * The passes run in the sampler kernel where WebAssembly runs (the same arithmetic).
 */
export function butterworthLowPass2(
  a: ArrayLike<number>,
  b: ArrayLike<number> | null,
  cutoffHz: number,
  fps: number,
  outA: Float64Array,
  outB: Float64Array | null,
  addA: ArrayLike<number> | null = null,
  addB: ArrayLike<number> | null = null,
): void {
  const n = a.length;
  if (b && b.length !== n) throw new RangeError(`butterworthLowPass2: lengths ${n} and ${b.length}`);
  if (n < 2) {
    for (let i = 0; i < n; i++) outA[i] = addA ? a[i] + addA[i] : a[i];
    if (b && outB) for (let i = 0; i < n; i++) outB[i] = addB ? b[i] + addB[i] : b[i];
    return;
  }
  const pad = Math.min(n - 1, Math.round(fps));
  const len = n + 2 * pad;
  if (padded.length < 2 * len) padded = new Float64Array(2 * len);
  const x = padded.subarray(0, 2 * len);
  const a0 = a[0];
  const b0 = b ? b[0] : 0;
  padAbout(a, pad, x, 0);
  if (b) padAbout(b, pad, x, 1);
  else for (let i = 1; i < 2 * len; i += 2) x[i] = 0;
  const c = new Float64Array(8);
  c.set(biquadCoefficients(cutoffHz, fps, BUTTER4_Q[0]), 0);
  c.set(biquadCoefficients(cutoffHz, fps, BUTTER4_Q[1]), 4);
  if (!butter4PairKernel(x, len, c)) {
    butter4Pass(x, 0, 1, len, c);
    butter4Pass(x, len - 1, -1, len, c);
  }
  unpad(x, 0, pad, a0, outA, addA);
  if (b && outB) unpad(x, 1, pad, b0, outB, addB);
}

/** butterworthLowPass2 of one signal: into `out` when given, plus `add` when given. */
export function butterworthLowPass(
  y: ArrayLike<number>,
  cutoffHz: number,
  fps: number,
  out: Float64Array = new Float64Array(y.length),
  add: ArrayLike<number> | null = null,
): Float64Array {
  butterworthLowPass2(y, null, cutoffHz, fps, out, null, add);
  return out;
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

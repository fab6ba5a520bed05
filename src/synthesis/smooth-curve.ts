/**
 * From a piecewise-constant sequence of state means (the paper's output) to a continuous curve: one knot
 * at the centre of every run of equal values, joined by monotone cubic Hermite interpolation
 * (Fritsch & Carlson 1980). The interpolant passes through every state mean, never overshoots between
 * knots (no invented peaks), and is C1 with no steps. A one-frame state visit still makes a V-shaped
 * twitch (about 1 degree in 2-3 frames), so a zero-phase 4th-order Butterworth low-pass at 7 Hz follows
 * (models/posture.ts butterworthLowPass). Power kept (|H|^4 of the forward-backward pair): 1.00 at 3 Hz,
 * 0.94 at the 4.6 Hz laugh pulse, 0.61 at 6 Hz, 0.0025 at 10 Hz and -56 dB at 15 Hz, where the twitches
 * are. Two centred 5-frame means kept 0.91, 0.81, 0.69, 0.34 and 0.07: less of the pulse, far more of
 * the twitches and steps (models/README.md, "Where the pulse band is lost").
 * Where WebAssembly runs, the Hermite curve is the samplers' kernel (models/wasm), the same arithmetic.
 */
import { FPS } from '../core/streams.ts';
import { butterworthLowPass, butterworthLowPass2 } from '../models/posture.ts';
import { stateMeanCurveKernel } from '../models/wasm/sampler-kernels.ts';

/** Cutoff (Hz) of the smooth output's low-pass. */
export const SMOOTH_CUTOFF_HZ = 7;

/** Knots (frame position, value) at the centre of each run of identical values. */
export function runKnots(values: ArrayLike<number>): { x: Float64Array; y: Float64Array } {
  const x = new Float64Array(values.length);
  const y = new Float64Array(values.length);
  const K = runKnotsInto(values, x, y);
  return { x: x.slice(0, K), y: y.slice(0, K) };
}

/** runKnots into caller buffers of at least values.length entries; returns the number of knots. */
function runKnotsInto(values: ArrayLike<number>, x: Float64Array, y: Float64Array): number {
  const n = values.length;
  let K = 0;
  let a = 0;
  for (let t = 1; t <= n; t++) {
    if (t === n || values[t] !== values[a]) {
      x[K] = (a + t - 1) / 2;
      y[K] = values[a];
      K++;
      a = t;
    }
  }
  return K;
}

/** Monotone cubic interpolation of the knots at frames 0..n-1 (constant before the first / after the last knot). */
export function pchip(
  x: Float64Array,
  y: Float64Array,
  n: number,
  out: Float64Array = new Float64Array(n),
): Float64Array {
  const K = x.length;
  return pchipInto(x, y, K, n, out, new Float64Array(3 * Math.max(K, 1)));
}

/** pchip over the first K knots; `work` holds at least 3K numbers (h, delta and the slopes m). */
function pchipInto(
  x: Float64Array,
  y: Float64Array,
  K: number,
  n: number,
  out: Float64Array,
  work: Float64Array,
): Float64Array {
  if (K === 0) return out;
  if (K === 1) return out.fill(y[0], 0, n);
  const h = work.subarray(0, K - 1);
  const delta = work.subarray(K, 2 * K - 1);
  const m = work.subarray(2 * K, 3 * K);
  for (let k = 0; k < K - 1; k++) {
    h[k] = x[k + 1] - x[k];
    delta[k] = (y[k + 1] - y[k]) / h[k];
  }
  for (let k = 1; k < K - 1; k++) {
    if (delta[k - 1] * delta[k] <= 0) m[k] = 0;
    else {
      const w1 = 2 * h[k] + h[k - 1];
      const w2 = h[k] + 2 * h[k - 1];
      m[k] = (w1 + w2) / (w1 / delta[k - 1] + w2 / delta[k]);
    }
  }
  // Flat ends: the curve settles on the first and last state means.
  m[0] = 0;
  m[K - 1] = 0;
  // Frame by frame as the formula reads (t <= x[0]: y[0]; t >= x[K-1]: y[K-1]; else the piece k with
  // x[k] < t <= x[k+1]), walked piece by piece so that each piece's knots are loaded once.
  const x0 = x[0];
  const xLast = x[K - 1];
  let t = 0;
  for (; t < n && t <= x0; t++) out[t] = y[0];
  for (let k = 0; k < K - 1 && t < n && t < xLast; k++) {
    const xk = x[k];
    const xk1 = x[k + 1];
    const hk = h[k];
    const yk = y[k];
    const yk1 = y[k + 1];
    const mk = m[k];
    const mk1 = m[k + 1];
    for (; t < n && t <= xk1 && t < xLast; t++) {
      const s = (t - xk) / hk;
      const s2 = s * s;
      const s3 = s2 * s;
      out[t] =
        (2 * s3 - 3 * s2 + 1) * yk +
        (s3 - 2 * s2 + s) * hk * mk +
        (-2 * s3 + 3 * s2) * yk1 +
        (s3 - s2) * hk * mk1;
    }
  }
  for (; t < n; t++) out[t] = y[K - 1];
  return out;
}

// Scratch for stateMeanCurve (synchronous, so one set per realm), grown on demand.
let knotX = new Float64Array(0);
let knotY = new Float64Array(0);
let work = new Float64Array(0);

/** The monotone cubic through the centres of the runs of a state-mean sequence, into `out`. */
export function stateMeanCurve(values: ArrayLike<number>, out: Float64Array): Float64Array {
  if (values instanceof Float64Array && stateMeanCurveKernel(values, out)) return out;
  const n = values.length;
  if (knotX.length < n) {
    knotX = new Float64Array(n);
    knotY = new Float64Array(n);
    work = new Float64Array(3 * n);
  }
  const K = runKnotsInto(values, knotX, knotY);
  return pchipInto(knotX, knotY, K, n, out, work);
}

/**
 * The smooth curve of a state-mean sequence (runKnots + pchip + the low-pass), into `out` when given;
 * with `add`, the curve plus add.
 */
export function smoothStateMeans(
  values: ArrayLike<number>,
  out: Float64Array = new Float64Array(values.length),
  add: Float64Array | null = null,
): Float64Array {
  stateMeanCurve(values, out);
  return butterworthLowPass(out, SMOOTH_CUTOFF_HZ, FPS, out, add);
}

/**
 * The smooth output's low-pass of several curves of one length, two per call (butterworthLowPass2):
 * outs[i] = low-pass(curves[i]) + adds[i] (outs may be the curves).
 */
export function smoothPairs(
  curves: readonly Float64Array[],
  outs: readonly Float64Array[],
  adds: readonly Float64Array[],
): void {
  for (let i = 0; i < curves.length; i += 2) {
    const j = i + 1 < curves.length ? i + 1 : -1;
    butterworthLowPass2(
      curves[i],
      j < 0 ? null : curves[j],
      SMOOTH_CUTOFF_HZ,
      FPS,
      outs[i],
      j < 0 ? null : outs[j],
      adds[i],
      j < 0 ? null : adds[j],
    );
  }
}

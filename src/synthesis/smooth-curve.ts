/**
 * From a piecewise-constant sequence of state means (the paper's output) to a continuous curve: one knot
 * at the centre of every run of equal values, joined by monotone cubic Hermite interpolation
 * (Fritsch & Carlson 1980). The interpolant passes through every state mean, so the shake keeps its
 * amplitude, it never overshoots between knots (no ringing, no invented peaks), and it is C1 with no steps.
 * A one-frame state visit still makes a V-shaped twitch (about 1 degree in 2-3 frames, twice the steepest
 * step of the recorded motion), so a 9-frame (72 ms) triangular low-pass, two centred 5-frame means,
 * follows: on the shipped models it halves the steepest step for under 1% of the shake's RMS.
 * Where WebAssembly runs, smoothStateMeans is the samplers' kernel (models/wasm), the same arithmetic.
 */
import { smoothKernel } from '../models/wasm/sampler-kernels.ts';

/** Half-width of each of the two centred moving means (2: 5 frames each, a 9-frame triangle). */
export const SMOOTH_HALF = 2;

/**
 * Centred moving mean over 2 * half + 1 frames, the window shrinking at the ends (so a constant stays
 * exact). Written plainly on purpose: it is cheap and its sums are reproducible term by term.
 * With `add` it writes mean + add[t] instead: the same bits as adding afterwards (IEEE addition is
 * commutative), one pass fewer.
 */
export function centredMean(
  x: ArrayLike<number>,
  half: number,
  out: Float64Array,
  add: Float64Array | null = null,
): Float64Array {
  const n = x.length;
  if (half !== SMOOTH_HALF || n < 2 * half + 1) {
    for (let t = 0; t < n; t++) out[t] = add ? edgeMean(x, half, t) + add[t] : edgeMean(x, half, t);
    return out;
  }
  for (const t of [0, 1, n - 2, n - 1]) out[t] = add ? edgeMean(x, half, t) + add[t] : edgeMean(x, half, t);
  // The full 5-frame windows written out (the same additions in the same order), the window's values
  // kept in locals as it slides: one load per frame instead of five.
  let x0 = x[0];
  let x1 = x[1];
  let x2 = x[2];
  let x3 = x[3];
  for (let t = 2; t < n - 2; t++) {
    const x4 = x[t + 2];
    let sum = 0;
    sum += x0;
    sum += x1;
    sum += x2;
    sum += x3;
    sum += x4;
    out[t] = add ? sum / 5 + add[t] : sum / 5;
    x0 = x1;
    x1 = x2;
    x2 = x3;
    x3 = x4;
  }
  return out;
}

/** The mean of x over [t - half, t + half] clipped to the signal. */
function edgeMean(x: ArrayLike<number>, half: number, t: number): number {
  const a = Math.max(0, t - half);
  const b = Math.min(x.length - 1, t + half);
  let sum = 0;
  for (let j = a; j <= b; j++) sum += x[j];
  return sum / (b - a + 1);
}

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

// Scratch for smoothStateMeans (synchronous, so one set per realm), grown on demand.
let knotX = new Float64Array(0);
let knotY = new Float64Array(0);
let work = new Float64Array(0);
let pass = new Float64Array(0);

/**
 * The smooth curve of a state-mean sequence (runKnots + pchip + triangular low-pass), into `out` when
 * given; with `add`, the curve plus add (centredMean).
 */
export function smoothStateMeans(
  values: ArrayLike<number>,
  out: Float64Array = new Float64Array(values.length),
  add: Float64Array | null = null,
): Float64Array {
  if (values instanceof Float64Array && smoothKernel(values, out, add)) return out;
  const n = values.length;
  if (knotX.length < n) {
    knotX = new Float64Array(n);
    knotY = new Float64Array(n);
    work = new Float64Array(3 * n);
    pass = new Float64Array(n);
  }
  const K = runKnotsInto(values, knotX, knotY);
  pchipInto(knotX, knotY, K, n, out, work);
  const mid = pass.subarray(0, n);
  centredMean(out, SMOOTH_HALF, mid);
  return centredMean(mid, SMOOTH_HALF, out, add);
}

/**
 * The samplers' draw from a softmax row (paper eq. 1): weights p_k = exp(v_k - max v) (the largest is
 * exactly 1) and the index rng.categorical would draw from them for the uniform u (categoricalIndex).
 *
 * Speed without changing a bit: Math.exp costs about 20 ns in V8, half of a sampler step. The two- and
 * three-way rows (the loop topology's) first decide with a polynomial exp (relative error below 2e-12,
 * table-driven range reduction) and keep that decision only when every comparison of categoricalIndex
 * clears its boundary by 1e-9 of the row sum, a thousand times the approximation's error plus rounding;
 * otherwise (about once in 1e9 draws) they recompute the weights with Math.exp and draw exactly. So the
 * index is always the one the exact weights give.
 */
import { categoricalIndex } from '../core/prng.ts';

const K_PER_X = 64 / Math.LN2;
const X_PER_K = Math.LN2 / 64;
/**
 * Below this the approximation returns 0: e^-40 < 5e-18, far under the decision margin (the row's
 * largest weight is 1), and every draw near a boundary is redone with Math.exp anyway.
 */
const EXP_FLOOR = -40;
const POW2 = Float64Array.from({ length: 1075 }, (_, n) => 2 ** -n);
const POW64 = Float64Array.from({ length: 64 }, (_, j) => 2 ** (j / 64));
/** 2^(-n/64) for n = 0 .. 64 * 40 / ln 2 (+1), as the product 2^-a * 2^(b/64): one load per exp. */
export const EXP2_TABLE = Float64Array.from(
  { length: Math.ceil(-EXP_FLOOR * K_PER_X) + 2 },
  (_, n) => POW2[-(-n >> 6)] * POW64[-n & 63],
);
/** Decision margin relative to the row sum (the approximation is good to ~2e-12). */
const MARGIN = 1e-9;
/** The draw's constants for the WebAssembly kernels (wasm/sampler-kernels.ts), in their order. */
export const SOFTMAX_DRAW_CONSTANTS = Float64Array.of(K_PER_X, X_PER_K, EXP_FLOOR, MARGIN, 1 / 6, 1 / 24);

/** exp(x) for x <= 0 to a relative error below 2e-12 (0 below EXP_FLOOR). */
function approxExp(x: number): number {
  if (x < EXP_FLOOR) return 0;
  const k = Math.floor(x * K_PER_X) | 0;
  const r = x - k * X_PER_K;
  // e^r for r in [0, ln2/64): Taylor to r^4, truncation < 1.3e-12.
  const er = 1 + r * (1 + r * (0.5 + r * (1 / 6 + r * (1 / 24))));
  return EXP2_TABLE[-k] * er;
}

const exact = new Float64Array(3);

/** The index for logits v0, v1, v2 and uniform u (see above). */
export function softmaxDraw3(v0: number, v1: number, v2: number, u: number): number {
  let mx = v0;
  if (v1 > mx) mx = v1;
  if (v2 > mx) mx = v2;
  const x0 = v0 - mx;
  const x1 = v1 - mx;
  const x2 = v2 - mx;
  const a0 = x0 === 0 ? 1 : approxExp(x0);
  const a1 = x1 === 0 ? 1 : approxExp(x1);
  const a2 = x2 === 0 ? 1 : approxExp(x2);
  const z = a0 + a1 + a2;
  const tol = MARGIN * z;
  const d0 = u * z - a0;
  if (d0 < -tol) return 0;
  if (d0 > tol) {
    const d1 = d0 - a1;
    if (d1 < -tol) return 1;
    if (d1 > tol && d1 - a2 < -tol) return 2;
  }
  exact[0] = x0 === 0 ? 1 : Math.exp(x0);
  exact[1] = x1 === 0 ? 1 : Math.exp(x1);
  exact[2] = x2 === 0 ? 1 : Math.exp(x2);
  return categoricalIndex(u, exact, 3);
}

/** The index for logits v0, v1 and uniform u (see above). */
export function softmaxDraw2(v0: number, v1: number, u: number): number {
  let mx = v0;
  if (v1 > mx) mx = v1;
  const x0 = v0 - mx;
  const x1 = v1 - mx;
  const a0 = x0 === 0 ? 1 : approxExp(x0);
  const a1 = x1 === 0 ? 1 : approxExp(x1);
  const z = a0 + a1;
  const tol = MARGIN * z;
  const d0 = u * z - a0;
  if (d0 < -tol) return 0;
  if (d0 > tol && d0 - a1 < -tol) return 1;
  exact[0] = x0 === 0 ? 1 : Math.exp(x0);
  exact[1] = x1 === 0 ? 1 : Math.exp(x1);
  return categoricalIndex(u, exact, 2);
}

/** Any row: logits[0..K) are replaced by their exact weights, then categoricalIndex. */
export function softmaxDraw(logits: Float64Array, K: number, u: number): number {
  if (K === 3) return softmaxDraw3(logits[0], logits[1], logits[2], u);
  if (K === 2) return softmaxDraw2(logits[0], logits[1], u);
  let mx = Number.NEGATIVE_INFINITY;
  for (let k = 0; k < K; k++) if (logits[k] > mx) mx = logits[k];
  for (let k = 0; k < K; k++) {
    const x = logits[k] - mx;
    logits[k] = x === 0 ? 1 : Math.exp(x);
  }
  return categoricalIndex(u, logits, K);
}

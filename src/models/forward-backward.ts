/**
 * Inference on one sparse-topology HMM chain (../shared/algorithms.md 1.2): scaled forward-backward
 * with log-emissions, time-varying transitions, expected transition counts accumulated straight
 * into sparse per-edge arrays, the forward filter + backward sampling pair (FFBS), and Viterbi.
 *
 * Conventions shared by every function here:
 * - States 0..N-1. Edges are the topology's allowed transitions in CSR order: the edges of state i
 *   are e = rowStart[i] .. rowStart[i+1]-1, edge e goes source[e] -> target[e], and edge
 *   rowStart[i] + k is succ[i][k] (so it matches the [i][k] arrays of model-types.ts).
 * - logEmis[t*N + j] = log b_j(y_t) (any additive per-frame constant is harmless).
 * - Transitions `trans` with `stride`: A_t(edge e) = trans[t*stride + e] is the probability of the
 *   move from frame t-1 to frame t (t >= 1; the t = 0 row is never read). stride = 0 means constant
 *   transitions (trans has nnz entries); stride = nnz means one row per frame (trans has T*nnz).
 */
import type { Rng } from '../core/prng.ts';

export interface Topology {
  readonly nStates: number;
  readonly succ: readonly (readonly number[])[];
  readonly nnz: number;
  /** Edges of state i: rowStart[i] .. rowStart[i+1]-1 (length N+1). */
  readonly rowStart: Int32Array;
  readonly source: Int32Array;
  readonly target: Int32Array;
  /** Incoming edges of state j: predEdge[predStart[j] .. predStart[j+1]-1] (length N+1). */
  readonly predStart: Int32Array;
  readonly predEdge: Int32Array;
}

export function compileTopology(succ: readonly (readonly number[])[]): Topology {
  const N = succ.length;
  const rowStart = new Int32Array(N + 1);
  for (let i = 0; i < N; i++) rowStart[i + 1] = rowStart[i] + succ[i].length;
  const nnz = rowStart[N];
  const source = new Int32Array(nnz);
  const target = new Int32Array(nnz);
  const inCount = new Int32Array(N);
  for (let i = 0; i < N; i++) {
    const seen = new Set<number>();
    for (let k = 0; k < succ[i].length; k++) {
      const j = succ[i][k];
      if (!Number.isInteger(j) || j < 0 || j >= N)
        throw new RangeError(`succ[${i}][${k}] = ${j} is not a state`);
      if (seen.has(j)) throw new RangeError(`succ[${i}] lists state ${j} twice`);
      seen.add(j);
      const e = rowStart[i] + k;
      source[e] = i;
      target[e] = j;
      inCount[j]++;
    }
  }
  const predStart = new Int32Array(N + 1);
  for (let j = 0; j < N; j++) predStart[j + 1] = predStart[j] + inCount[j];
  const predEdge = new Int32Array(nnz);
  const fill = predStart.slice(0, N);
  for (let e = 0; e < nnz; e++) predEdge[fill[target[e]]++] = e;
  return { nStates: N, succ, nnz, rowStart, source, target, predStart, predEdge };
}

/** Flattens per-state rows A[i][k] (model-types.ts layout) into an edge array. */
export function flattenRows(topo: Topology, rows: readonly (readonly number[])[]): Float64Array {
  const out = new Float64Array(topo.nnz);
  for (let i = 0; i < topo.nStates; i++) {
    const base = topo.rowStart[i];
    const n = topo.rowStart[i + 1] - base;
    if (rows[i].length !== n)
      throw new RangeError(`row ${i} has ${rows[i].length} entries, topology has ${n}`);
    for (let k = 0; k < n; k++) out[base + k] = rows[i][k];
  }
  return out;
}

/** Inverse of flattenRows. */
export function unflattenRows(topo: Topology, edges: ArrayLike<number>, offset = 0): number[][] {
  const rows: number[][] = [];
  for (let i = 0; i < topo.nStates; i++) {
    const row: number[] = [];
    for (let e = topo.rowStart[i]; e < topo.rowStart[i + 1]; e++) row.push(edges[offset + e]);
    rows.push(row);
  }
  return rows;
}

export interface ForwardResult {
  /** log p(y_1..T). -Infinity when no allowed path explains the data. */
  logLik: number;
  /** Filtered alpha_t(j) = p(s_t = j | y_1..t), T*N. */
  alpha: Float64Array;
  /** Scaled emissions e_t(j) = exp(logEmis - m_t), T*N (floored at 1e-300). */
  emis: Float64Array;
  /** Scale factors c_t (T). */
  scale: Float64Array;
}

const EMIS_FLOOR = 1e-300;

/** Emissions scaled per frame: emis[t*N + j] = exp(logEmis - m_t) (floored at 1e-300), logMax[t] = m_t. */
export interface ScaledEmissions {
  emis: Float64Array;
  logMax: Float64Array;
  /** False when some frame has no finite log-emission (the data is impossible under the model). */
  finite: boolean;
}

/** Precompute once when the emissions stay fixed across EM iterations (the paper's hand-set Gaussians). */
export function scaleEmissions(logEmis: ArrayLike<number>, T: number, N: number): ScaledEmissions {
  const emis = new Float64Array(T * N);
  const logMax = new Float64Array(T);
  let finite = true;
  for (let t = 0; t < T; t++) {
    const row = t * N;
    let m = Number.NEGATIVE_INFINITY;
    for (let j = 0; j < N; j++) if (logEmis[row + j] > m) m = logEmis[row + j];
    if (!Number.isFinite(m)) {
      finite = false;
      m = 0;
    }
    logMax[t] = m;
    for (let j = 0; j < N; j++) {
      const v = Math.exp(logEmis[row + j] - m);
      emis[row + j] = Math.max(v, EMIS_FLOOR);
    }
  }
  return { emis, logMax, finite };
}

/** Scaled forward pass (algorithms.md 1.2). */
export function forwardFilter(
  topo: Topology,
  pi: ArrayLike<number>,
  logEmis: ArrayLike<number>,
  T: number,
  trans: ArrayLike<number>,
  stride: number,
): ForwardResult {
  return forwardFilterScaled(topo, pi, scaleEmissions(logEmis, T, topo.nStates), T, trans, stride);
}

/** Reusable buffers of forwardFilterScaled / forwardBackwardScaled for sequences up to `capacity` frames. */
export interface ChainWorkspace {
  capacity: number;
  alpha: Float64Array;
  gamma: Float64Array;
  scale: Float64Array;
}

export function chainWorkspace(nStates: number, capacity: number): ChainWorkspace {
  return {
    capacity,
    alpha: new Float64Array(capacity * nStates),
    gamma: new Float64Array(capacity * nStates),
    scale: new Float64Array(capacity),
  };
}

/**
 * forwardFilter on precomputed scaled emissions (the returned `emis` is the given array). With `work`
 * (capacity >= T, sized for this topology's states) alpha and scale are views of its buffers.
 */
export function forwardFilterScaled(
  topo: Topology,
  pi: ArrayLike<number>,
  scaled: ScaledEmissions,
  T: number,
  trans: ArrayLike<number>,
  stride: number,
  work?: ChainWorkspace,
): ForwardResult {
  const N = topo.nStates;
  const { source, predStart, predEdge } = topo;
  const { emis, logMax } = scaled;
  const alpha = work ? work.alpha.subarray(0, T * N) : new Float64Array(T * N);
  const scale = work ? work.scale.subarray(0, T) : new Float64Array(T);
  if (!scaled.finite) {
    alpha.fill(0);
    scale.fill(0);
    return { logLik: Number.NEGATIVE_INFINITY, alpha, emis, scale };
  }
  let logLik = 0;
  for (let t = 0; t < T; t++) {
    const row = t * N;
    if (t === 0) {
      for (let j = 0; j < N; j++) alpha[j] = pi[j] * emis[j];
    } else {
      const prev = row - N;
      const tb = t * stride;
      // Incoming edges in ascending edge order: the same sums as scattering over the edges in CSR order.
      for (let j = 0; j < N; j++) {
        let a = 0;
        for (let q = predStart[j]; q < predStart[j + 1]; q++) {
          const e = predEdge[q];
          a += alpha[prev + source[e]] * trans[tb + e];
        }
        alpha[row + j] = a * emis[row + j];
      }
    }
    let c = 0;
    for (let j = 0; j < N; j++) c += alpha[row + j];
    if (!(c > 0)) {
      alpha.fill(0, row + N);
      scale.fill(0, t);
      return { logLik: Number.NEGATIVE_INFINITY, alpha, emis, scale };
    }
    scale[t] = c;
    const inv = 1 / c;
    for (let j = 0; j < N; j++) alpha[row + j] *= inv;
    logLik += Math.log(c) + logMax[t];
  }
  return { logLik, alpha, emis, scale };
}

export interface PosteriorOptions {
  /** If given, xi_t(e) summed over t = 1..T-1 is ADDED into it (length nnz). */
  xiSum?: Float64Array;
  /** If given, xi_t(e) is WRITTEN at xiFrames[t*nnz + e] for t >= 1; row 0 is set to 0 (length T*nnz). */
  xiFrames?: Float64Array;
  /** Reusable buffers (capacity >= T); the returned gamma is then a view of work.gamma. */
  work?: ChainWorkspace;
}

export interface PosteriorResult {
  logLik: number;
  /** gamma_t(j) = p(s_t = j | y_1..T), T*N; rows sum to 1. */
  gamma: Float64Array;
}

/**
 * Forward-backward for one sequence (algorithms.md 1.2): log-likelihood, state posteriors gamma and the
 * expected transition counts xi, accumulated per edge without ever forming a T*N*N array.
 * Cost O(T * nnz). When logLik is -Infinity, gamma is all zeros and nothing is accumulated.
 */
export function forwardBackward(
  topo: Topology,
  pi: ArrayLike<number>,
  logEmis: ArrayLike<number>,
  T: number,
  trans: ArrayLike<number>,
  stride: number,
  options: PosteriorOptions = {},
): PosteriorResult {
  return forwardBackwardScaled(topo, pi, scaleEmissions(logEmis, T, topo.nStates), T, trans, stride, options);
}

/** forwardBackward on precomputed scaled emissions (scaleEmissions), for repeated EM passes. */
export function forwardBackwardScaled(
  topo: Topology,
  pi: ArrayLike<number>,
  scaled: ScaledEmissions,
  T: number,
  trans: ArrayLike<number>,
  stride: number,
  options: PosteriorOptions = {},
): PosteriorResult {
  const N = topo.nStates;
  const { nnz, target, rowStart } = topo;
  const { xiSum, xiFrames, work } = options;
  const gamma = work ? work.gamma.subarray(0, T * N) : new Float64Array(T * N);
  if (T === 0) return { logLik: 0, gamma };
  const fwd = forwardFilterScaled(topo, pi, scaled, T, trans, stride, work);
  if (!Number.isFinite(fwd.logLik)) {
    if (work) gamma.fill(0);
    return { logLik: fwd.logLik, gamma };
  }
  const { alpha, emis, scale } = fwd;
  const beta = new Float64Array(N);
  const nextBeta = new Float64Array(N);
  const w = new Float64Array(N); // e_{t+1}(j) beta_{t+1}(j) / c_{t+1}
  beta.fill(1);
  if (xiFrames) for (let e = 0; e < nnz; e++) xiFrames[e] = 0;
  for (let t = T - 1; t >= 0; t--) {
    const row = t * N;
    let gs = 0;
    for (let j = 0; j < N; j++) {
      const g = alpha[row + j] * beta[j];
      gamma[row + j] = g;
      gs += g;
    }
    const ig = 1 / gs;
    for (let j = 0; j < N; j++) gamma[row + j] *= ig;
    if (t === 0) break;
    // xi_t(e) = alpha_{t-1}(i) A_t(e) e_t(j) beta_t(j) / c_t and beta_{t-1}.
    const prev = row - N;
    const tb = t * stride;
    const ic = 1 / scale[t];
    for (let j = 0; j < N; j++) w[j] = emis[row + j] * beta[j] * ic;
    for (let i = 0; i < N; i++) {
      let b = 0;
      const ai = alpha[prev + i];
      for (let e = rowStart[i]; e < rowStart[i + 1]; e++) {
        const v = trans[tb + e] * w[target[e]];
        b += v;
        const xi = ai * v;
        if (xiSum) xiSum[e] += xi;
        if (xiFrames) xiFrames[t * nnz + e] = xi;
      }
      nextBeta[i] = b;
    }
    beta.set(nextBeta);
  }
  return { logLik: fwd.logLik, gamma };
}

/**
 * Backward sampling of a state path from a forward filter (FFBS: Carter & Kohn 1994; algorithms.md 3.2a):
 * s_{T-1} ~ alpha_{T-1}, then s_t ~ alpha_t(i) A_{t+1}(i, s_{t+1}) over the predecessors of s_{t+1}.
 */
export function sampleBackward<O extends Int32Array | Int16Array = Int32Array>(
  topo: Topology,
  alpha: ArrayLike<number>,
  T: number,
  trans: ArrayLike<number>,
  stride: number,
  rng: Rng,
  out: O = new Int32Array(T) as O,
): O {
  const N = topo.nStates;
  const { predStart, predEdge, source } = topo;
  if (T === 0) return out;
  const w = new Float64Array(N);
  for (let j = 0; j < N; j++) w[j] = alpha[(T - 1) * N + j];
  out[T - 1] = rng.categorical(w, N);
  for (let t = T - 2; t >= 0; t--) {
    const j = out[t + 1];
    const tb = (t + 1) * stride;
    const n = predStart[j + 1] - predStart[j];
    for (let p = 0; p < n; p++) {
      const e = predEdge[predStart[j] + p];
      w[p] = alpha[t * N + source[e]] * trans[tb + e];
    }
    out[t] = source[predEdge[predStart[j] + rng.categorical(w, n)]];
  }
  return out;
}

/** One exact posterior path sample: forward filter then backward sampling. */
export function ffbs(
  topo: Topology,
  pi: ArrayLike<number>,
  logEmis: ArrayLike<number>,
  T: number,
  trans: ArrayLike<number>,
  stride: number,
  rng: Rng,
): { path: Int32Array; logLik: number } {
  const fwd = forwardFilter(topo, pi, logEmis, T, trans, stride);
  if (!Number.isFinite(fwd.logLik)) return { path: new Int32Array(T), logLik: fwd.logLik };
  return { path: sampleBackward(topo, fwd.alpha, T, trans, stride, rng), logLik: fwd.logLik };
}

/** Most likely state path (Viterbi in the log domain) and its joint log-probability log p(s*, y). */
export function viterbi(
  topo: Topology,
  pi: ArrayLike<number>,
  logEmis: ArrayLike<number>,
  T: number,
  trans: ArrayLike<number>,
  stride: number,
): { path: Int32Array; logProb: number } {
  const N = topo.nStates;
  const { nnz, source, target } = topo;
  const path = new Int32Array(T);
  if (T === 0) return { path, logProb: 0 };
  let delta = new Float64Array(N);
  let next = new Float64Array(N);
  const back = new Int32Array(T * N);
  for (let j = 0; j < N; j++) delta[j] = Math.log(pi[j]) + logEmis[j];
  const logA = new Float64Array(nnz);
  for (let t = 1; t < T; t++) {
    const tb = t * stride;
    if (t === 1 || stride !== 0) for (let e = 0; e < nnz; e++) logA[e] = Math.log(trans[tb + e]);
    next.fill(Number.NEGATIVE_INFINITY);
    for (let e = 0; e < nnz; e++) {
      const v = delta[source[e]] + logA[e];
      const j = target[e];
      if (v > next[j]) {
        next[j] = v;
        back[t * N + j] = source[e];
      }
    }
    for (let j = 0; j < N; j++) next[j] += logEmis[t * N + j];
    const tmp = delta;
    delta = next;
    next = tmp;
  }
  let best = 0;
  for (let j = 1; j < N; j++) if (delta[j] > delta[best]) best = j;
  const logProb = delta[best];
  path[T - 1] = best;
  for (let t = T - 1; t > 0; t--) path[t - 1] = back[t * N + path[t]];
  return { path, logProb };
}

/** Draws a state path from the model itself (no observations): s_0 ~ pi, s_t ~ A_t(s_{t-1}, .). */
export function samplePath(
  topo: Topology,
  pi: ArrayLike<number>,
  T: number,
  trans: ArrayLike<number>,
  stride: number,
  rng: Rng,
  out: Int32Array = new Int32Array(T),
): Int32Array {
  if (T === 0) return out;
  out[0] = rng.categorical(pi, topo.nStates);
  const w = new Float64Array(topo.nStates);
  for (let t = 1; t < T; t++) {
    const i = out[t - 1];
    const base = topo.rowStart[i];
    const n = topo.rowStart[i + 1] - base;
    const tb = t * stride + base;
    for (let k = 0; k < n; k++) w[k] = trans[tb + k];
    out[t] = topo.target[base + rng.categorical(w, n)];
  }
  return out;
}

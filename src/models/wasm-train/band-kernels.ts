/**
 * The band fits' kernels (switching-chains.ts, softmax-regression.ts): one switching sequence's emissions,
 * transitions and forward-backward (with the LHMM E-step's sums), and the softmax regression's example
 * sums, each laid out in the kernel's scratch space for the call.
 */
import { Layout } from '../../core/wasm-kernel.ts';
import type { Topology } from '../forward-backward.ts';
import type { SoftmaxData } from '../softmax-regression.ts';
import {
  ensure,
  type Exports,
  mem32,
  mem64,
  scratch,
  scratchGeneration,
  scratchStart,
  trainKernel,
} from './train-kernels.ts';

/** Each group's Gaussians (N per group): means, 1/sd and log sd + log sqrt(2 pi). */
export interface GroupGaussians {
  N: number;
  mu: Float64Array;
  inv: Float64Array;
  logSd: Float64Array;
}

/** Each frame's transitions: the LHMM row set of its group, or the softmax of its group's TPLHMM weights. */
export type SwitchingTransitions =
  | { rows: readonly Float64Array[] }
  | { Wf: readonly Float64Array[]; D: number; phi: ArrayLike<number> };

/** switching-chains.ts eStepRows' accumulators, added into by the kernel after the sequence's posterior. */
export interface LhmmStats {
  /** 1 / sd^2 and the means of the shared chain's states. */
  inv2: Float64Array;
  means: ArrayLike<number>;
  counts: readonly Float64Array[];
  A: Float64Array;
  B: Float64Array;
  n: Float64Array;
}

/**
 * forward-backward.ts forwardBackwardScaled (with xiFrames) of one switching sequence in the kernel, its
 * transitions built there too (switching-chains.ts lhmmTrans or tp-loop-hmm.ts softmaxRowsInto per group),
 * and with `stats` (a finite log-likelihood only) eStepRows' sums of the sequence added into them.
 * gamma and xi are views of the kernel's memory, valid until the next call. Null when the kernel is
 * unavailable.
 */
export function switchingPosterior(
  topo: Topology,
  pi: ArrayLike<number>,
  gauss: GroupGaussians,
  y: ArrayLike<number>,
  T: number,
  group: Int32Array,
  tr: SwitchingTransitions,
  stats?: LhmmStats,
): { logLik: number; gamma: Float64Array; xi: Float64Array } | null {
  const k = trainKernel();
  if (!k) return null;
  const N = topo.nStates;
  const { nnz } = topo;
  const G = 'rows' in tr ? tr.rows.length : tr.Wf.length;
  const D = 'rows' in tr ? 0 : tr.D;
  const origin = scratchStart();
  const L = new Layout(origin);
  const a = {
    tp: L.take(4 * 5),
    rowStart: L.take(4 * (N + 1)),
    source: L.take(4 * nnz),
    target: L.take(4 * nnz),
    predStart: L.take(4 * (N + 1)),
    predEdge: L.take(4 * nnz),
    pi: L.take(8 * N),
    emis: L.take(8 * T * N),
    logMax: L.take(8 * T),
    group: L.take(4 * T),
    weights: L.take(8 * G * nnz * Math.max(D, 1)),
    phi: L.take(8 * T * D),
    trans: L.take(8 * T * nnz),
    alpha: L.take(8 * T * N),
    scale: L.take(8 * T),
    gamma: L.take(8 * T * N),
    xi: L.take(8 * T * nnz),
    beta: L.take(8 * N),
    nextBeta: L.take(8 * N),
    w: L.take(8 * N),
    y: L.take(8 * T),
    mu: L.take(8 * gauss.mu.length),
    inv: L.take(8 * gauss.mu.length),
    logSd: L.take(8 * gauss.mu.length),
    lb: L.take(8 * N),
    inv2: L.take(stats ? 8 * N : 0),
    means: L.take(stats ? 8 * N : 0),
    counts: L.take(stats ? 8 * G * nnz : 0),
    gainA: L.take(stats ? 8 * G : 0),
    gainB: L.take(stats ? 8 * G : 0),
    gainN: L.take(stats ? 8 * G : 0),
  };
  ensure(k, origin + L.bytes);
  mem32[a.tp >> 2] = a.rowStart;
  mem32[(a.tp >> 2) + 1] = a.source;
  mem32[(a.tp >> 2) + 2] = a.target;
  mem32[(a.tp >> 2) + 3] = a.predStart;
  mem32[(a.tp >> 2) + 4] = a.predEdge;
  mem32.set(topo.rowStart, a.rowStart >> 2);
  mem32.set(topo.source, a.source >> 2);
  mem32.set(topo.target, a.target >> 2);
  mem32.set(topo.predStart, a.predStart >> 2);
  mem32.set(topo.predEdge, a.predEdge >> 2);
  for (let j = 0; j < N; j++) mem64[(a.pi >> 3) + j] = pi[j];
  mem32.set(group.subarray(0, T), a.group >> 2);
  if (y instanceof Float64Array) mem64.set(y.subarray(0, T), a.y >> 3);
  else for (let t = 0; t < T; t++) mem64[(a.y >> 3) + t] = y[t];
  mem64.set(gauss.mu, a.mu >> 3);
  mem64.set(gauss.inv, a.inv >> 3);
  mem64.set(gauss.logSd, a.logSd >> 3);
  const buf = mem64.buffer;
  if (!k.groupEmissions(N, a.mu, a.inv, a.logSd, a.y, a.group, T, a.lb, a.emis, a.logMax))
    return {
      logLik: Number.NEGATIVE_INFINITY,
      gamma: new Float64Array(T * N),
      xi: new Float64Array(T * nnz),
    };
  if ('rows' in tr) {
    for (let g = 0; g < G; g++) mem64.set(tr.rows[g], (a.weights >> 3) + g * nnz);
    k.lhmmTrans(nnz, a.weights, a.group, T, a.trans);
  } else {
    for (let g = 0; g < G; g++) mem64.set(tr.Wf[g], (a.weights >> 3) + g * nnz * D);
    const phi = tr.phi;
    const at = a.phi >> 3;
    if (phi instanceof Float64Array) mem64.set(phi.subarray(0, T * D), at);
    else for (let i = 0; i < T * D; i++) mem64[at + i] = phi[i];
    k.softmaxTrans(N, nnz, a.rowStart, a.weights, D, a.phi, a.group, T, a.trans);
  }
  const logLik = k.forwardBackward(
    N,
    nnz,
    a.tp,
    a.pi,
    a.emis,
    a.logMax,
    T,
    a.trans,
    a.alpha,
    a.scale,
    a.gamma,
    a.xi,
    a.beta,
    a.nextBeta,
    a.w,
  );
  if (stats && Number.isFinite(logLik)) {
    const { counts } = stats;
    mem64.set(stats.inv2, a.inv2 >> 3);
    for (let j = 0; j < N; j++) mem64[(a.means >> 3) + j] = stats.means[j];
    for (let g = 0; g < G; g++) mem64.set(counts[g], (a.counts >> 3) + g * nnz);
    mem64.set(stats.A, a.gainA >> 3);
    mem64.set(stats.B, a.gainB >> 3);
    mem64.set(stats.n, a.gainN >> 3);
    k.lhmmStats(N, nnz, T, a.group, a.gamma, a.xi, a.y, a.inv2, a.means, a.counts, a.gainA, a.gainB, a.gainN);
    for (let g = 0; g < G; g++)
      counts[g].set(mem64.subarray((a.counts >> 3) + g * nnz, (a.counts >> 3) + (g + 1) * nnz));
    stats.A.set(mem64.subarray(a.gainA >> 3, (a.gainA >> 3) + G));
    stats.B.set(mem64.subarray(a.gainB >> 3, (a.gainB >> 3) + G));
    stats.n.set(mem64.subarray(a.gainN >> 3, (a.gainN >> 3) + G));
  }
  return { logLik, gamma: new Float64Array(buf, a.gamma, T * N), xi: new Float64Array(buf, a.xi, T * nnz) };
}

/** The examples last placed for softmaxSums, with their work areas (valid while the scratch space is unused by others). */
let placedSoftmax: {
  data: SoftmaxData;
  use: number;
  a: Record<
    'features' | 'targets' | 'weights' | 'W' | 'grad' | 'acc' | 'p' | 'outer' | 'cjk' | 'probs',
    number
  >;
  /** The weights of the last softmaxSums call, its value and gradient (probs holds its probabilities). */
  last: { W: Float64Array; value: number; grad: Float64Array } | null;
} | null = null;

function placeSoftmax(k: Exports, data: SoftmaxData): NonNullable<typeof placedSoftmax> {
  if (placedSoftmax && placedSoftmax.data === data && placedSoftmax.use === scratchGeneration())
    return placedSoftmax;
  const { nClasses: K, dim: D, nExamples: M } = data;
  const P = K * D;
  const nPair = (K * (K + 1)) / 2;
  const nOuter = (D * (D + 1)) / 2;
  const L = new Layout();
  const o = {
    features: L.take(8 * M * D),
    targets: L.take(8 * M * K),
    weights: L.take(8 * M),
    W: L.take(8 * P),
    grad: L.take(8 * P),
    acc: L.take(8 * nPair * nOuter),
    p: L.take(8 * K),
    outer: L.take(8 * nOuter),
    cjk: L.take(8 * nPair),
    probs: L.take(8 * M * K),
  };
  const base = scratch(k, L.bytes);
  const a = Object.fromEntries(Object.entries(o).map(([key, v]) => [key, base + v])) as typeof o;
  mem64.set(data.features.subarray(0, M * D), a.features >> 3);
  mem64.set(data.targets.subarray(0, M * K), a.targets >> 3);
  mem64.set(data.weights.subarray(0, M), a.weights >> 3);
  placedSoftmax = { data, use: scratchGeneration(), a, last: null };
  return placedSoftmax;
}

/**
 * softmax-regression.ts softmaxObjective's example sums in the kernel: the value; the gradient added into
 * grad (K*D, zeros on entry) and, with acc (zeros on entry), the Hessian's packed sums. The examples stay
 * placed for the next calls on the same data. Null when the kernel is unavailable.
 */
export function softmaxSumsKernel(
  data: SoftmaxData,
  W: Float64Array,
  grad: Float64Array,
  acc: Float64Array | null,
): number | null {
  const k = trainKernel();
  if (!k) return null;
  const placed = placeSoftmax(k, data);
  const { a, last } = placed;
  const { nClasses: K, dim: D, nExamples: M } = data;
  if (acc) mem64.fill(0, a.acc >> 3, (a.acc >> 3) + acc.length);
  if (acc && last && sameBits(last.W, W)) {
    // Newton asks for the Hessian where the last evaluation was: its numbers, and the Hessian from its probabilities.
    k.softmaxHess(K, D, M, a.features, a.targets, a.weights, a.probs, a.acc, a.outer, a.cjk);
    grad.set(last.grad);
    acc.set(mem64.subarray(a.acc >> 3, (a.acc >> 3) + acc.length));
    return last.value;
  }
  mem64.set(W, a.W >> 3);
  mem64.fill(0, a.grad >> 3, (a.grad >> 3) + K * D);
  const v = k.softmaxSums(
    K,
    D,
    M,
    a.features,
    a.targets,
    a.weights,
    a.W,
    a.grad,
    acc ? a.acc : 0,
    a.p,
    a.outer,
    a.cjk,
    a.probs,
  );
  grad.set(mem64.subarray(a.grad >> 3, (a.grad >> 3) + K * D));
  if (acc) acc.set(mem64.subarray(a.acc >> 3, (a.acc >> 3) + acc.length));
  placed.last = { W: W.slice(), value: v, grad: grad.slice() };
  return v;
}

/** softmax-regression.ts softmaxValue's example sum in the kernel, or null. */
export function softmaxValueKernel(data: SoftmaxData, W: Float64Array): number | null {
  const k = trainKernel();
  if (!k) return null;
  const { a } = placeSoftmax(k, data);
  mem64.set(W, a.W >> 3);
  return k.softmaxValueSum(
    data.nClasses,
    data.dim,
    data.nExamples,
    a.features,
    a.targets,
    a.weights,
    a.W,
    a.p,
  );
}

function sameBits(a: Float64Array, b: Float64Array): boolean {
  if (a.length !== b.length) return false;
  for (let i = 0; i < a.length; i++) if (!Object.is(a[i], b[i])) return false;
  return true;
}

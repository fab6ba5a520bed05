/**
 * The training kernels in WebAssembly (assembly/train.ts, built into train-wasm.ts), bit-identical to the
 * JS loops they port and faster (the JS pays a bounds and type check per typed-array access): the band
 * fits' forward-backward with its per-frame transitions, the coupling M-step's objective and the coupling
 * E-step's conditional filter. Where WebAssembly cannot be
 * instantiated the JS loops run, with the same results. Memory: blocks allocated above the module's data
 * and released by their owner (an E-step shard holds its sequences for the whole MCEM; an M-step its
 * examples for one call); views of the memory are rebuilt whenever it grows.
 */
import type { Rng } from '../../core/prng.ts';
import { growMemory, instantiateKernel } from '../../core/wasm-kernel.ts';
import { sampleBackward, type Topology } from '../forward-backward.ts';
import type { CoupledStructure, SequenceFrames } from '../coupled/structure.ts';
import type { SoftmaxData } from '../softmax-regression.ts';
import { TRAIN_WASM_BASE64 } from './train-wasm.ts';

interface Exports {
  memory: WebAssembly.Memory;
  loopFive(
    n: number,
    base: number,
    ix: number,
    deg: number,
    chosen: number,
    same: number,
    memo: number,
    x: number,
    grad: number,
    v0: number,
  ): number;
  conditionalFilter(
    C: number,
    chains: number,
    eu: number,
    seq: number,
    c: number,
    T: number,
    coupled: number,
    A: number,
    E: number,
    alpha: number,
    scale: number,
    ebeta: number,
    num: number,
    den: number,
    eR: number,
    tk: number,
  ): void;
  lhmmTrans(nnz: number, rows: number, group: number, T: number, out: number): void;
  softmaxTrans(
    N: number,
    nnz: number,
    rowStart: number,
    Wf: number,
    D: number,
    phi: number,
    group: number,
    T: number,
    out: number,
  ): void;
  groupEmissions(
    N: number,
    mu: number,
    inv: number,
    logSd: number,
    y: number,
    group: number,
    T: number,
    lb: number,
    emis: number,
    logMax: number,
  ): number;
  forwardBackward(
    N: number,
    nnz: number,
    tp: number,
    pi: number,
    emis: number,
    logMax: number,
    T: number,
    trans: number,
    alpha: number,
    scale: number,
    gamma: number,
    xi: number,
    beta: number,
    nextBeta: number,
    w: number,
  ): number;
  softmaxSums(
    K: number,
    D: number,
    M: number,
    features: number,
    targets: number,
    weights: number,
    W: number,
    grad: number,
    acc: number,
    p: number,
    outer: number,
    cjk: number,
    probs: number,
  ): number;
  lhmmStats(
    N: number,
    nnz: number,
    T: number,
    group: number,
    gamma: number,
    xi: number,
    y: number,
    inv2: number,
    means: number,
    counts: number,
    A: number,
    B: number,
    n: number,
  ): void;
  softmaxHess(
    K: number,
    D: number,
    M: number,
    features: number,
    targets: number,
    weights: number,
    probs: number,
    acc: number,
    outer: number,
    cjk: number,
  ): void;
  softmaxValueSum(
    K: number,
    D: number,
    M: number,
    features: number,
    targets: number,
    weights: number,
    W: number,
    p: number,
  ): number;
}

let kernel: Exports | null | undefined;
let enabled = true;
/** First byte above the module's own data. */
let workStart = 0;
let mem32 = new Int32Array(0);
let mem64 = new Float64Array(0);

function viewMemory(k: Exports): void {
  mem32 = new Int32Array(k.memory.buffer);
  mem64 = new Float64Array(k.memory.buffer);
}

function load(): Exports | null {
  if (kernel !== undefined) return kernel;
  kernel = instantiateKernel<Exports>('train', TRAIN_WASM_BASE64);
  if (kernel) {
    viewMemory(kernel);
    workStart = mem64.byteLength;
  }
  return kernel;
}

function ensure(k: Exports, bytes: number): void {
  if (growMemory(k.memory, bytes, mem64.byteLength)) viewMemory(k);
}

/** Live blocks, start -> end; a new block goes above the highest. */
const live = new Map<number, number>();
/** Counts the uses of the scratch space above the blocks (a placement there is valid while it is unchanged). */
let scratchUse = 0;

function allocate(k: Exports, bytes: number): number {
  scratchUse++;
  let top = workStart;
  for (const end of live.values()) top = Math.max(top, end);
  const at = (top + 15) & ~15;
  ensure(k, at + bytes);
  live.set(at, at + bytes);
  return at;
}

function release(at: number): void {
  live.delete(at);
}

/** Space for one call above every live block (not kept: the next call reuses it). */
function scratch(k: Exports, bytes: number): number {
  const at = scratchStart();
  ensure(k, at + bytes);
  return at;
}

/** Where scratch space starts (the caller ensures the memory reaches its end). */
function scratchStart(): number {
  scratchUse++;
  let top = workStart;
  for (const end of live.values()) top = Math.max(top, end);
  return (top + 15) & ~15;
}

/** Bump placement inside one block: addresses (from `origin`) of consecutive arrays, 16-byte aligned. */
class Layout {
  bytes = 0;
  constructor(private readonly origin = 0) {}
  take(bytes: number): number {
    const at = this.bytes;
    this.bytes = (at + bytes + 15) & ~15;
    return this.origin + at;
  }
}

function trainKernel(): Exports | null {
  return enabled ? load() : null;
}

/** Switch the kernels off (true: on again), so tests can compare them with the JS loops. */
export function useTrainKernels(on: boolean): void {
  enabled = on;
}

/** The coupling M-step's examples placed in the kernel, evaluated per L-BFGS step (mStepU's loopFive). */
export interface LoopFiveKernel {
  /** The ridge part is in grad and v0; returns the objective and adds the examples' gradient into grad. */
  objective(x: Float64Array, grad: Float64Array, v0: number): number;
  /** Frees the examples' block. */
  release(): void;
}

/**
 * Places n examples (base 3 doubles each, 15 parent indices each written by `fillIx` into the view it is
 * given, deg, chosen and same: switching-coupling.ts CouplingExamples) for tables of `size` doubles; null
 * when the kernel is unavailable.
 */
export function loopFiveKernel(
  n: number,
  base: Float64Array,
  deg: Int32Array,
  chosen: Int32Array,
  same: Int32Array,
  size: number,
  fillIx: (ix: Int32Array) => void,
): LoopFiveKernel | null {
  const k = trainKernel();
  if (!k) return null;
  const block = allocate(k, 16 * size + 8 * 3 * n + 4 * 18 * n + 32 * n);
  const xAt = block;
  const gradAt = xAt + 8 * size;
  const baseAt = gradAt + 8 * size;
  const memoAt = baseAt + 8 * 3 * n;
  const ixAt = memoAt + 32 * n;
  const degAt = ixAt + 4 * 15 * n;
  const chosenAt = degAt + 4 * n;
  const sameAt = chosenAt + 4 * n;
  mem64.set(base.subarray(0, 3 * n), baseAt >> 3);
  fillIx(mem32.subarray(ixAt >> 2, (ixAt >> 2) + 15 * n));
  mem32.set(deg.subarray(0, n), degAt >> 2);
  mem32.set(chosen.subarray(0, n), chosenAt >> 2);
  mem32.set(same.subarray(0, n), sameAt >> 2);
  return {
    objective(x, grad, v0) {
      mem64.set(x, xAt >> 3);
      mem64.set(grad, gradAt >> 3);
      const v = k.loopFive(n, baseAt, ixAt, degAt, chosenAt, sameAt, memoAt, xAt, gradAt, v0);
      grad.set(mem64.subarray(gradAt >> 3, (gradAt >> 3) + size));
      return v;
    },
    release: () => release(block),
  };
}

/**
 * The Gibbs E-step of one CouplingShard in the kernel (gibbs-ffbs.ts gibbsSweep and initialPaths with
 * conditionalChain + forwardFilter in WebAssembly; the backward sampling stays the shared core's JS, on
 * views of the kernel's filter, so the Rng sees the same calls). Holds the chains' tables, every
 * sequence's emissions and own-chain factors and the joint paths; the coupling's exp(U) tables are copied
 * in by setCoupling.
 */
export class GibbsKernel {
  private readonly block: number;
  private readonly chainsAt: number;
  private readonly euAt: number;
  private readonly euTables: number[][];
  private readonly seqAt: number[];
  private readonly statesAt: number[][];
  private readonly w: Record<'A' | 'E' | 'alpha' | 'scale' | 'ebeta' | 'num' | 'den' | 'eR' | 'tk', number>;

  private constructor(
    private readonly k: Exports,
    private readonly m: CoupledStructure,
    private readonly frames: readonly SequenceFrames[],
  ) {
    const { C, chains } = m;
    const L = new Layout();
    const chainsAt = L.take(4 * 8 * C);
    const tables = chains.map((ch) => ({
      off: L.take(4 * (ch.N + 1)),
      tgt: L.take(4 * ch.nnz),
      src: L.take(4 * ch.nnz),
      predOff: L.take(4 * (ch.N + 1)),
      predEdge: L.take(4 * ch.nnz),
      pi: L.take(8 * ch.N),
    }));
    const euAt = L.take(4 * C * C);
    const euTables = chains.map((ch, c) => chains.map((chd, d) => (d === c ? 0 : L.take(8 * chd.N * ch.N))));
    const seqAt = frames.map(() => L.take(4 * 3 * C));
    const seqData = frames.map((f) =>
      chains.map((ch) => ({ eB: L.take(8 * f.T * ch.N), eW: L.take(8 * f.T * ch.nnz), s: L.take(2 * f.T) })),
    );
    let maxT = 1;
    for (const f of frames) maxT = Math.max(maxT, f.T);
    const maxN = Math.max(...chains.map((ch) => ch.N));
    const maxNnz = Math.max(...chains.map((ch) => ch.nnz));
    const maxDeg = Math.max(...chains.map((ch) => ch.maxDeg));
    const w = {
      A: L.take(8 * maxT * maxNnz),
      E: L.take(8 * maxT * maxN),
      alpha: L.take(8 * maxT * maxN),
      scale: L.take(8 * maxT),
      ebeta: L.take(8 * maxN),
      num: L.take(8 * maxN),
      den: L.take(8 * maxN),
      eR: L.take(8 * maxDeg),
      tk: L.take(4 * maxDeg),
    };
    this.block = allocate(k, L.bytes);
    const at = (o: number) => this.block + o;
    for (const [c, ch] of chains.entries()) {
      const tb = tables[c];
      const meta = [ch.N, ch.nnz, tb.off, tb.tgt, tb.src, tb.predOff, tb.predEdge, tb.pi];
      for (let q = 0; q < 8; q++) mem32[(at(chainsAt) >> 2) + 8 * c + q] = q < 2 ? meta[q] : at(meta[q]);
      mem32.set(ch.off, at(tb.off) >> 2);
      mem32.set(ch.tgt, at(tb.tgt) >> 2);
      mem32.set(ch.src, at(tb.src) >> 2);
      mem32.set(ch.predOff, at(tb.predOff) >> 2);
      mem32.set(ch.predEdge, at(tb.predEdge) >> 2);
      mem64.set(ch.pi, at(tb.pi) >> 3);
      for (let d = 0; d < C; d++) mem32[(at(euAt) >> 2) + c * C + d] = d === c ? 0 : at(euTables[c][d]);
    }
    for (const [r, f] of frames.entries())
      for (let c = 0; c < C; c++) {
        const sd = seqData[r][c];
        mem32[(at(seqAt[r]) >> 2) + 3 * c] = at(sd.eB);
        mem32[(at(seqAt[r]) >> 2) + 3 * c + 1] = at(sd.eW);
        mem32[(at(seqAt[r]) >> 2) + 3 * c + 2] = at(sd.s);
        mem64.set(f.frames[c].eB, at(sd.eB) >> 3);
        mem64.set(f.frames[c].eW, at(sd.eW) >> 3);
      }
    this.chainsAt = at(chainsAt);
    this.euAt = at(euAt);
    this.euTables = euTables.map((row) => row.map((o) => (o === 0 ? 0 : at(o))));
    this.seqAt = seqAt.map(at);
    this.statesAt = seqData.map((row) => row.map((sd) => at(sd.s)));
    this.w = Object.fromEntries(Object.entries(w).map(([key, o]) => [key, at(o)])) as typeof w;
  }

  /** The kernel for a shard's sequences, or null when it is unavailable. */
  static open(m: CoupledStructure, frames: readonly SequenceFrames[]): GibbsKernel | null {
    const k = trainKernel();
    return k ? new GibbsKernel(k, m, frames) : null;
  }

  /** Copies the structure's current exp(U) tables in. */
  setCoupling(): void {
    const { C, eU } = this.m;
    for (let c = 0; c < C; c++)
      for (let d = 0; d < C; d++) if (d !== c) mem64.set(eU[c][d]!, this.euTables[c][d] >> 3);
  }

  /** Sequence r's joint path (views of the kernel's memory, valid until it grows). */
  states(r: number): Int16Array[] {
    const T = this.frames[r].T;
    return this.statesAt[r].map((at) => new Int16Array(mem64.buffer, at, T));
  }

  /** gibbs-ffbs.ts ffbsChain without gamma. */
  private ffbs(r: number, c: number, rng: Rng, coupled: boolean): void {
    const { w, m } = this;
    const T = this.frames[r].T;
    this.k.conditionalFilter(
      m.C,
      this.chainsAt,
      this.euAt,
      this.seqAt[r],
      c,
      T,
      coupled ? 1 : 0,
      w.A,
      w.E,
      w.alpha,
      w.scale,
      w.ebeta,
      w.num,
      w.den,
      w.eR,
      w.tk,
    );
    const ch = m.chains[c];
    const buf = mem64.buffer;
    sampleBackward(
      ch.topo,
      new Float64Array(buf, w.alpha, T * ch.N),
      T,
      new Float64Array(buf, w.A, T * ch.nnz),
      ch.nnz,
      rng,
      new Int16Array(buf, this.statesAt[r][c], T),
    );
  }

  /** gibbs-ffbs.ts initialPaths. */
  initial(r: number, rng: Rng): void {
    for (let c = 0; c < this.m.C; c++) this.ffbs(r, c, rng, false);
  }

  /** gibbs-ffbs.ts gibbsSweep. */
  sweep(r: number, rng: Rng, order: Int32Array): void {
    const C = this.m.C;
    for (let c = 0; c < C; c++) order[c] = c;
    for (let c = C - 1; c > 0; c--) {
      const q = rng.int(c + 1);
      const tmp = order[c];
      order[c] = order[q];
      order[q] = tmp;
    }
    for (let q = 0; q < C; q++) this.ffbs(r, order[q], rng, true);
  }

  close(): void {
    release(this.block);
  }
}

/** Each group's Gaussians (N per group): means, 1/sd and log sd + log sqrt(2 pi). */
export interface GroupGaussians {
  N: number;
  mu: Float64Array;
  inv: Float64Array;
  logSd: Float64Array;
}

/** Whether the kernels are on and WebAssembly runs here. */
export function trainKernelsActive(): boolean {
  return trainKernel() !== null;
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

/** The examples last placed for softmaxSums, with their work areas (valid while scratchUse is unchanged). */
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
  if (placedSoftmax && placedSoftmax.data === data && placedSoftmax.use === scratchUse) return placedSoftmax;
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
  placedSoftmax = { data, use: scratchUse, a, last: null };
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

/**
 * The training kernels in WebAssembly (assembly/train.ts, built into train-wasm.ts), bit-identical to the
 * JS loops they port and faster (the JS pays a bounds and type check per typed-array access): the band
 * fits' forward-backward with its per-frame emissions and transitions and the TPLHMM M-step's softmax sums
 * (band-kernels.ts), the coupling E-step's conditional filter and M-step objective (coupling-kernels.ts).
 * Where WebAssembly cannot be instantiated the JS loops run, with the same results. This module holds the
 * instance and its memory: blocks allocated above the module's data and released by their owner (an
 * E-step shard holds its sequences for the whole MCEM; an M-step its examples for one call), scratch
 * space above them for one call; views of the memory are rebuilt whenever it grows.
 */
import { growMemory, instantiateKernel } from '../../core/wasm-kernel.ts';
import { TRAIN_WASM_BASE64 } from './train-wasm.ts';

export interface Exports {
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
export let mem32 = new Int32Array(0);
export let mem64 = new Float64Array(0);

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

export function ensure(k: Exports, bytes: number): void {
  if (growMemory(k.memory, bytes, mem64.byteLength)) viewMemory(k);
}

/** Live blocks, start -> end; a new block goes above the highest. */
const live = new Map<number, number>();
/** Counts the uses of the scratch space above the blocks (a placement there is valid while it is unchanged). */
let scratchUse = 0;

/** The scratch space's use count now (band-kernels.ts keeps a placement while it is unchanged). */
export function scratchGeneration(): number {
  return scratchUse;
}

/** A block that stays until released, above every live block. */
export function allocate(k: Exports, bytes: number): number {
  const at = scratch(k, bytes);
  live.set(at, at + bytes);
  return at;
}

export function release(at: number): void {
  live.delete(at);
}

/** Space for one call above every live block (not kept: the next call reuses it). */
export function scratch(k: Exports, bytes: number): number {
  const at = scratchStart();
  ensure(k, at + bytes);
  return at;
}

/** Where scratch space starts (the caller ensures the memory reaches its end). */
export function scratchStart(): number {
  scratchUse++;
  let top = workStart;
  for (const end of live.values()) top = Math.max(top, end);
  return (top + 15) & ~15;
}

export function trainKernel(): Exports | null {
  return enabled ? load() : null;
}

/** Switch the kernels off (true: on again), so tests can compare them with the JS loops. */
export function useTrainKernels(on: boolean): void {
  enabled = on;
}

/** Whether the kernels are on and WebAssembly runs here. */
export function trainKernelsActive(): boolean {
  return trainKernel() !== null;
}

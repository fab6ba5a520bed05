/**
 * The duration-aware Viterbi's forward recursion in WebAssembly (wasm/assembly/viterbi.ts, shipped as
 * base64 in wasm/viterbi-wasm.ts), bit-identical to the JS loop of duration-viterbi.ts
 * (tests/transcription/duration-viterbi.test.ts checks both against each other); where WebAssembly
 * cannot be instantiated the JS loop runs. The arrays of one decode are copied in, the scores and
 * back-pointers out.
 */
import { growMemory, instantiateKernel } from '../core/wasm-kernel.ts';
import { VITERBI_WASM_BASE64 } from './wasm/viterbi-wasm.ts';

interface Exports {
  memory: WebAssembly.Memory;
  forward(
    A: number,
    T: number,
    cum: number,
    entry: number,
    entryFrom: number,
    delta: number,
    backD: number,
    backPrev: number,
    wDur: number,
    wOff: number,
    dMin: number,
    dMax: number,
    wTrans: number,
  ): void;
}

let exports: Exports | null | undefined;
let enabled = true;

function load(): Exports | null {
  if (exports === undefined) exports = instantiateKernel<Exports>('Viterbi', VITERBI_WASM_BASE64);
  return exports;
}

/** Switch the kernel off (true: on again), so tests can compare it with the JS loop. */
export function useViterbiKernel(on: boolean): void {
  enabled = on;
}

export interface ForwardInput {
  /** Active classes and frames. */
  A: number;
  T: number;
  /** Class-major cumulative frame scores, A x (T + 1). */
  cum: Float64Array;
  /** Start score of each active class at frame 0. */
  initial: Float64Array;
  /** Per active class: w_d log p(d), d = 0..maxFrames. */
  wDur: readonly Float64Array[];
  dMin: Int32Array;
  dMax: Int32Array;
  /** w_a log a (active x active, row = from). */
  wTrans: Float64Array;
}

/**
 * delta, backD and backPrev time-major over the active classes (t * A + a; backPrev an active index,
 * -1 for none), rows 1..T; null when the kernel is not available.
 */
export function kernelForward(
  x: ForwardInput,
): { delta: Float64Array; backD: Int32Array; backPrev: Int32Array } | null {
  if (!enabled) return null;
  const k = load();
  if (k === null) return null;
  const { A, T } = x;
  const n = A * (T + 1);
  const durLen = x.wDur.reduce((s, w) => s + w.length, 0);
  let at = 1024;
  const slot = (bytes: number) => {
    const a = at;
    at = (at + bytes + 15) & ~15;
    return a;
  };
  const cumAt = slot(8 * n);
  const entryAt = slot(8 * n);
  const entryFromAt = slot(4 * n);
  const deltaAt = slot(8 * n);
  const backDAt = slot(4 * n);
  const backPrevAt = slot(4 * n);
  const wDurAt = slot(8 * durLen);
  const wOffAt = slot(4 * A);
  const dMinAt = slot(4 * A);
  const dMaxAt = slot(4 * A);
  const wTransAt = slot(8 * A * A);
  growMemory(k.memory, at);
  const b = k.memory.buffer;
  new Float64Array(b, cumAt, n).set(x.cum);
  const entry = new Float64Array(b, entryAt, n).fill(Number.NEGATIVE_INFINITY);
  for (let a = 0; a < A; a++) entry[a * (T + 1)] = x.initial[a];
  new Int32Array(b, entryFromAt, n).fill(-1);
  const wDur = new Float64Array(b, wDurAt, durLen);
  const wOff = new Int32Array(b, wOffAt, A);
  let off = 0;
  for (let a = 0; a < A; a++) {
    wOff[a] = off;
    wDur.set(x.wDur[a], off);
    off += x.wDur[a].length;
  }
  new Int32Array(b, dMinAt, A).set(x.dMin);
  new Int32Array(b, dMaxAt, A).set(x.dMax);
  new Float64Array(b, wTransAt, A * A).set(x.wTrans);
  k.forward(
    A,
    T,
    cumAt,
    entryAt,
    entryFromAt,
    deltaAt,
    backDAt,
    backPrevAt,
    wDurAt,
    wOffAt,
    dMinAt,
    dMaxAt,
    wTransAt,
  );
  return {
    delta: new Float64Array(b, deltaAt, n).slice(),
    backD: new Int32Array(b, backDAt, n).slice(),
    backPrev: new Int32Array(b, backPrevAt, n).slice(),
  };
}

/**
 * The log-mel front end's WebAssembly kernel (wasm/assembly/log-mel.ts, shipped as base64 in
 * wasm/log-mel-wasm.ts): band powers of frames two at a time in SIMD lanes, bit-identical to the JS
 * path of log-mel.ts (tests/transcription/log-mel.test.ts checks both against each other). WebAssembly
 * with SIMD is in Node 20, workers and current browsers; where the module cannot be instantiated (no
 * SIMD, a CSP that forbids WebAssembly) log-mel.ts runs its JS loop. The module is under 4 kB, so it
 * compiles synchronously even on a browser's main thread.
 *
 * Memory: the tables of the current plan (window, bit reversal, twiddles, filterbank) are copied in
 * when the plan changes; each call copies a span of samples (as f64, exactly) in and the band powers out.
 */
import { growMemory, instantiateKernel } from '../core/wasm-kernel.ts';
import { LOG_MEL_WASM_BASE64 } from './wasm/log-mel-wasm.ts';

interface Exports {
  memory: WebAssembly.Memory;
  setPlan(
    m: number,
    first: number,
    winLen: number,
    nMel: number,
    win: number,
    rev: number,
    tw: number,
    split: number,
    firstBins: number,
    off: number,
    weights: number,
    work: number,
  ): void;
  bandPowers(span: number, starts: number, nFrames: number, out: number): void;
}

/** What the kernel needs of a log-mel plan (log-mel.ts builds it). */
export interface KernelPlan {
  nFft: number;
  winLen: number;
  nMel: number;
  win: Float64Array;
  first: Int32Array;
  off: Int32Array;
  weights: Float64Array;
}

/** Frames per call: bounds the span copied in (at 192 kHz about 3 MB). */
export const KERNEL_CHUNK_FRAMES = 256;

let exports: Exports | null | undefined;
let enabled = true;
let current: KernelPlan | null = null;
let workEnd = 0;
let memoryBuffer: ArrayBuffer = new ArrayBuffer(0);

function load(): Exports | null {
  if (exports !== undefined) return exports;
  exports = instantiateKernel<Exports>('log-mel', LOG_MEL_WASM_BASE64);
  if (exports) memoryBuffer = exports.memory.buffer;
  return exports;
}

function ensure(k: Exports, bytes: number): void {
  growMemory(k.memory, bytes);
  memoryBuffer = k.memory.buffer;
}

/** Whether the kernel runs here (WebAssembly with SIMD available and the kernel switched on). */
export function logMelKernelAvailable(): boolean {
  return enabled && load() !== null;
}

/** Switch the kernel off (true: on again), so tests can compare it with the JS loop. */
export function useLogMelKernel(on: boolean): void {
  enabled = on;
}

/**
 * The FFT tables exactly as src/analysis/pow2-fft.ts (Pow2Fft of size m) and fft.ts (RealFft of size
 * nFft, radix 1) build them: the same expressions, so the same doubles.
 */
function fftTables(nFft: number): {
  m: number;
  first: number;
  rev: Uint32Array;
  tw: Float64Array;
  split: Float64Array;
} {
  const m = nFft >> 1;
  let bits = 0;
  while (1 << bits < m) bits++;
  const rev = new Uint32Array(m);
  for (let i = 0; i < m; i++) {
    let r = 0;
    for (let b = 0; b < bits; b++) if (i & (1 << b)) r |= 1 << (bits - 1 - b);
    rev[i] = r;
  }
  const first = bits % 2 === 0 ? 4 : 8;
  const parts: number[] = [];
  for (let q = first; 4 * q <= m; q *= 4) {
    for (let j = 0; j < q; j++) {
      const ang = (-2 * Math.PI * j) / (4 * q);
      parts.push(Math.cos(2 * ang), Math.sin(2 * ang), Math.cos(ang), Math.sin(ang));
      parts.push(Math.cos(3 * ang), Math.sin(3 * ang));
    }
  }
  const h = m >> 1;
  const split = new Float64Array(2 * (h + 1));
  for (let k = 0; k <= h; k++) {
    split[2 * k] = Math.cos((2 * Math.PI * k) / nFft);
    split[2 * k + 1] = -Math.sin((2 * Math.PI * k) / nFft);
  }
  return { m, first, rev, tw: Float64Array.from(parts), split };
}

function place(k: Exports, plan: KernelPlan): void {
  const { m, first, rev, tw, split } = fftTables(plan.nFft);
  let at = 0;
  const slot = (bytes: number) => {
    const a = at;
    at = (at + bytes + 15) & ~15;
    return a;
  };
  const winAt = slot(8 * plan.winLen);
  const revAt = slot(4 * m);
  const twAt = slot(8 * tw.length);
  const splitAt = slot(8 * split.length);
  const firstAt = slot(4 * plan.nMel);
  const offAt = slot(4 * (plan.nMel + 1));
  const weightAt = slot(8 * plan.weights.length);
  const workAt = slot(32 * m * 2 + 16 * (m + 1));
  // Tables and work area from byte 1024 on (the module's own data sits below).
  const base = 1024;
  ensure(k, base + at);
  const b = memoryBuffer;
  new Float64Array(b, base + winAt, plan.winLen).set(plan.win);
  new Uint32Array(b, base + revAt, m).set(rev);
  new Float64Array(b, base + twAt, tw.length).set(tw);
  new Float64Array(b, base + splitAt, split.length).set(split);
  new Int32Array(b, base + firstAt, plan.nMel).set(plan.first);
  new Int32Array(b, base + offAt, plan.nMel + 1).set(plan.off);
  new Float64Array(b, base + weightAt, plan.weights.length).set(plan.weights);
  k.setPlan(
    m,
    first,
    plan.winLen,
    plan.nMel,
    base + winAt,
    base + revAt,
    base + twAt,
    base + splitAt,
    base + firstAt,
    base + offAt,
    base + weightAt,
    base + workAt,
  );
  workEnd = base + at;
  current = plan;
}

/**
 * Band powers (before scaling and log) of the frames whose windows start at `starts` (samples of x,
 * may reach outside it: zeros there), into out[k * nMel + b]; false when the kernel is not available.
 */
export function kernelBandPowers(
  plan: KernelPlan,
  x: Float32Array | Float64Array,
  starts: Int32Array,
  out: Float64Array,
): boolean {
  if (!enabled || plan.nFft < 8) return false;
  const k = load();
  if (k === null) return false;
  if (current !== plan) place(k, plan);
  const n = starts.length;
  const spanStart = n > 0 ? starts[0] : 0;
  const spanLen = n > 0 ? starts[n - 1] + plan.winLen - spanStart : 0;
  const startsAt = workEnd;
  const spanAt = (startsAt + 4 * n + 15) & ~15;
  const outAt = (spanAt + 8 * spanLen + 15) & ~15;
  ensure(k, outAt + 8 * n * plan.nMel);
  const b = memoryBuffer;
  const st = new Int32Array(b, startsAt, n);
  for (let i = 0; i < n; i++) st[i] = starts[i] - spanStart;
  const span = new Float64Array(b, spanAt, spanLen);
  const a = Math.max(0, spanStart);
  const e = Math.min(x.length, spanStart + spanLen);
  // Zeros where the windows reach past the signal (the JS path's zero padding), the samples elsewhere.
  if (e > a) {
    span.fill(0, 0, a - spanStart);
    span.set(x.subarray(a, e), a - spanStart);
    span.fill(0, e - spanStart);
  } else span.fill(0);
  k.bandPowers(spanAt, startsAt, n, outAt);
  out.set(new Float64Array(b, outAt, n * plan.nMel));
  return true;
}

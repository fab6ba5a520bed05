/**
 * The laughter voice's per-sample loops in WebAssembly (wasm/assembly/voice.ts, shipped as base64 in
 * wasm/voice-wasm.ts): render-voice.ts's sample loop and the calibration's intensity and gain loops of
 * planner/render-laugh-audio.ts, bit-identical to the JS loops (tests/voice/voice-kernel.test.ts checks
 * both against each other). Where WebAssembly cannot be instantiated, or a cosine's argument is beyond
 * the kernel's argument reduction, the callers run their JS loops. The arrays of one call are copied
 * in, the samples out.
 */
import { growMemory, instantiateKernel, Layout } from '../core/wasm-kernel.ts';
import type { Rng } from '../core/prng.ts';
import { VOICE_WASM_BASE64 } from './wasm/voice-wasm.ts';

interface Exports {
  memory: WebAssembly.Memory;
  render(
    nS: number,
    nCtl: number,
    ctl: number,
    par: number,
    ne: number,
    nNe: number,
    rng: number,
    out: number,
    xs: number,
    work: number,
  ): number;
  blockSize(): number;
  failed(): number;
  intensity(
    x: number,
    n: number,
    nFrames: number,
    centres: number,
    half: number,
    weights: number,
    weightSum: number,
    out: number,
  ): void;
  applyGain(x: number, nS: number, fs: number, lin: number, n: number, fps: number): void;
  heapBase(): number;
}

let exports: Exports | null | undefined;
let enabled = true;

function load(): Exports | null {
  if (!enabled) return null;
  if (exports === undefined) exports = instantiateKernel<Exports>('voice', VOICE_WASM_BASE64);
  return exports;
}

/** Switch the kernel off (true: on again), so tests can compare it with the JS loops. */
export function useVoiceKernel(on: boolean): void {
  enabled = on;
}

/** Byte offsets of consecutive 16-byte aligned slots from the kernel's heap base. */
function layout(k: Exports, bytes: number[]): number[] {
  const L = new Layout((k.heapBase() + 15) & ~15);
  const out = bytes.map((b) => L.take(b));
  growMemory(k.memory, L.origin + L.bytes);
  return out;
}

export interface SampleLoopInput {
  /** Controls on the grid: amplitudes of voicing, aspiration and nareal noise, F0 (nCtl each). */
  av: Float64Array;
  ah: Float64Array;
  an: Float64Array;
  f0: Float64Array;
  /** F1-F3 and B1-B3 per control frame (6 nCtl). */
  fm: Float64Array;
  /** fs, cr, tp, tn, jitter, shimmer, breathiness, preEmphasis, noise floor, output gain. */
  scalars: readonly number[];
  /** The F4 and F5 resonators' coefficients (A, B, C each). */
  upper: ArrayLike<number>;
  /** The nareal resonators' coefficients (A, B, C per resonator) and gains. */
  narealCoefs: Float64Array;
  narealGains: readonly number[];
  rng: Rng;
  /** The noise word the loop starts from. */
  noiseWord: number;
}

/**
 * render-voice.ts's sample loop into `out` (nS samples); returns the noise word it ends on, with the
 * Rng advanced as the JS loop advances it, or null (nothing changed) when the kernel cannot run it.
 */
export function kernelSampleLoop(x: SampleLoopInput, out: Float32Array): number | null {
  const k = load();
  const nCtl = x.av.length;
  if (k === null || nCtl < 2 || out.length === 0) return null;
  const nNe = x.narealGains.length;
  const [ctlAt, parAt, neAt, rngAt, outAt, workAt] = layout(k, [
    80 * nCtl,
    128,
    48 * nNe,
    32,
    4 * out.length,
    36 * k.blockSize(),
  ]);
  const b = k.memory.buffer;
  const ctl = new Float64Array(b, ctlAt, 10 * nCtl);
  ctl.set(x.av, 0);
  ctl.set(x.ah, nCtl);
  ctl.set(x.an, 2 * nCtl);
  ctl.set(x.f0, 3 * nCtl);
  ctl.set(x.fm, 4 * nCtl);
  const par = new Float64Array(b, parAt, 16);
  par.set(x.scalars, 0);
  par.set(x.upper, 10);
  const ne = new Float64Array(b, neAt, 6 * nNe);
  for (let j = 0; j < nNe; j++) {
    ne[j * 6] = x.narealCoefs[j * 3];
    ne[j * 6 + 1] = x.narealCoefs[j * 3 + 1];
    ne[j * 6 + 2] = x.narealCoefs[j * 3 + 2];
    ne[j * 6 + 3] = x.narealGains[j];
    ne[j * 6 + 4] = 0;
    ne[j * 6 + 5] = 0;
  }
  const rw = new Int32Array(b, rngAt, 8);
  rw.set(x.rng.words, 0);
  const spare = x.rng.pendingNormal;
  rw[4] = spare === null ? 0 : 1;
  new Float64Array(b, rngAt + 24, 1)[0] = spare ?? 0;
  const word = k.render(out.length, nCtl, ctlAt, parAt, neAt, nNe, rngAt, outAt, x.noiseWord, workAt);
  if (k.failed()) return null;
  out.set(new Float32Array(b, outAt, out.length));
  x.rng.words.set(rw.subarray(0, 4));
  x.rng.pendingNormal = rw[4] ? new Float64Array(b, rngAt + 24, 1)[0] : null;
  return word;
}

/** Praat's intensity window (analysis/praat-intensity.ts IntensityWindow) as the kernel reads it. */
export interface KernelWindow {
  half: number;
  weights: Float64Array;
  weightSum: number;
}

export interface CalibrationInput {
  fs: number;
  window: KernelWindow;
  /** The analysis frames' centre samples (0-based). */
  centres: Int32Array;
  /** The gain grid's length and rate. */
  nGain: number;
  fps: number;
  passes: number;
  /** From the frames' weighted mean squares / 4e-10 to the linear gain per grid frame. */
  gainOf: (meanSquares: Float64Array) => Float64Array;
}

/**
 * The calibration passes on `x` in place: per pass, the frames' mean squares (praat-intensity.ts
 * frameDb before its logarithm, no mean subtraction), `gainOf`, then the gain applied as
 * render-laugh-audio.ts applyGain. False (x unchanged) when the kernel cannot run.
 */
export function kernelCalibrate(x: Float32Array, c: CalibrationInput): boolean {
  const k = load();
  const nF = c.centres.length;
  if (k === null || x.length === 0 || nF === 0 || c.nGain === 0) return false;
  const w = c.window;
  const [xAt, centresAt, weightsAt, msAt, linAt] = layout(k, [
    4 * x.length,
    4 * nF,
    8 * w.weights.length,
    8 * nF,
    8 * c.nGain,
  ]);
  const b = k.memory.buffer;
  const xs = new Float32Array(b, xAt, x.length);
  xs.set(x);
  new Int32Array(b, centresAt, nF).set(c.centres);
  new Float64Array(b, weightsAt, w.weights.length).set(w.weights);
  const ms = new Float64Array(b, msAt, nF);
  const lin = new Float64Array(b, linAt, c.nGain);
  for (let pass = 0; pass < c.passes; pass++) {
    k.intensity(xAt, x.length, nF, centresAt, w.half, weightsAt, w.weightSum, msAt);
    lin.set(c.gainOf(ms));
    k.applyGain(xAt, x.length, c.fs, linAt, c.nGain, c.fps);
  }
  x.set(xs);
  return true;
}

/**
 * Log-mel spectrogram on the feature grid (frame k centred at k / fps, as extractFeatures),
 * on the analysis part's real FFT (src/analysis/fft.ts, used read-only).
 *
 * Band powers are scaled so that they are mean-square contributions (Parseval), i.e. the same
 * sound gives the same band levels at any sample rate once the band lies below Nyquist; levels
 * are in dB re 4e-10 (Praat's intensity reference, ../shared/algorithms.md 6.2), floored at
 * `floorDb` (default 0 dB), which also covers digital silence.
 */

import { type RealFft, realFft } from '../analysis/fft.ts';
import { FPS } from '../core/streams.ts';
import { KERNEL_CHUNK_FRAMES, kernelBandPowers } from './log-mel-kernel.ts';

export interface LogMelOptions {
  fps: number;
  nMel: number;
  /** Analysis window length in seconds (Hann). */
  windowSeconds: number;
  fMin: number;
  fMax: number;
  /** Level floor in dB re 4e-10 (band powers below it, digital silence included, are set to it). */
  floorDb: number;
}

export const DEFAULT_LOG_MEL: LogMelOptions = {
  fps: FPS,
  nMel: 20,
  windowSeconds: 0.025,
  fMin: 60,
  fMax: 8000,
  floorDb: 0,
};

const hzToMel = (f: number): number => 2595 * Math.log10(1 + f / 700);
const melToHz = (m: number): number => 700 * (10 ** (m / 2595) - 1);

/** Triangular mel filters (HTK-style mel scale), as sparse [firstBin, weights] per band. */
export function melFilterbank(
  nFft: number,
  sampleRate: number,
  nMel: number,
  fMin: number,
  fMax: number,
): { first: number; weights: Float64Array }[] {
  const mMin = hzToMel(fMin);
  const mMax = hzToMel(fMax);
  const edges: number[] = [];
  for (let i = 0; i < nMel + 2; i++) edges.push(melToHz(mMin + ((mMax - mMin) * i) / (nMel + 1)));
  const binHz = sampleRate / nFft;
  const nyquistBin = nFft / 2;
  const bands: { first: number; weights: Float64Array }[] = [];
  for (let b = 0; b < nMel; b++) {
    const lo = edges[b];
    const mid = edges[b + 1];
    const hi = edges[b + 2];
    const first = Math.max(0, Math.ceil(lo / binHz));
    const last = Math.min(nyquistBin, Math.floor(hi / binHz));
    const w: number[] = [];
    for (let k = first; k <= last; k++) {
      const f = k * binHz;
      w.push(f <= mid ? (f - lo) / (mid - lo) : (hi - f) / (hi - mid));
    }
    // A band narrower than one bin (low bands at a coarse resolution) takes its nearest bin.
    if (w.every((x) => x <= 0)) {
      const k = Math.min(nyquistBin, Math.round(mid / binHz));
      bands.push({ first: k, weights: new Float64Array([mid < sampleRate / 2 ? 1 : 0]) });
    } else {
      bands.push({ first, weights: new Float64Array(w.map((x) => Math.max(0, x))) });
    }
  }
  return bands;
}

/** What one (sample rate, options) pair needs, built once: window, FFT, flat sparse filterbank, buffers. */
interface LogMelPlan {
  nFft: number;
  nMel: number;
  fps: number;
  winLen: number;
  halfWin: number;
  win: Float64Array;
  fft: RealFft;
  /** Band b sums weights[off[b] .. off[b + 1]) times the power of bins first[b] ... */
  first: Int32Array;
  off: Int32Array;
  weights: Float64Array;
  scale: number;
  powerFloor: number;
  /** The windowed frame; its tail [winLen, nFft) is zero once and stays so. */
  frame: Float64Array;
  power: Float64Array;
}

const plans = new Map<string, LogMelPlan>();

function logMelPlan(sampleRate: number, o: LogMelOptions): LogMelPlan {
  const key = `${sampleRate} ${o.fps} ${o.nMel} ${o.windowSeconds} ${o.fMin} ${o.fMax} ${o.floorDb}`;
  const cached = plans.get(key);
  if (cached) return cached;
  const winLen = Math.max(2, Math.round(o.windowSeconds * sampleRate));
  let nFft = 4;
  while (nFft < winLen) nFft <<= 1;
  const win = new Float64Array(winLen);
  let sumW2 = 0;
  for (let i = 0; i < winLen; i++) {
    win[i] = 0.5 - 0.5 * Math.cos((2 * Math.PI * (i + 0.5)) / winLen);
    sumW2 += win[i] * win[i];
  }
  const bands = melFilterbank(nFft, sampleRate, o.nMel, o.fMin, o.fMax);
  const first = new Int32Array(o.nMel);
  const off = new Int32Array(o.nMel + 1);
  for (let b = 0; b < o.nMel; b++) {
    first[b] = bands[b].first;
    off[b + 1] = off[b] + bands[b].weights.length;
  }
  const weights = new Float64Array(off[o.nMel]);
  for (let b = 0; b < o.nMel; b++) weights.set(bands[b].weights, off[b]);
  const plan: LogMelPlan = {
    nFft,
    nMel: o.nMel,
    fps: o.fps,
    winLen,
    halfWin: Math.floor(winLen / 2),
    win,
    fft: realFft(nFft),
    first,
    off,
    weights,
    scale: 2 / (nFft * sumW2),
    powerFloor: 4e-10 * 10 ** (o.floorDb / 10),
    frame: new Float64Array(nFft),
    power: new Float64Array(nFft / 2 + 1),
  };
  plans.set(key, plan);
  return plan;
}

/**
 * Log-mel levels in dB, frame-major: out[k * nMel + b]. nFrames = round(duration * fps), the
 * grid of extractFeatures. Bands above Nyquist (low sample rates) sit at the 0 dB floor.
 * Per frame: a Hann-windowed frame (zero-padded to a power of 2), its power spectrum by the real
 * FFT (half-size complex FFT and split), the non-zero filter weights only. Nothing is allocated
 * per frame; the plan (window, FFT tables, filterbank) is built once per sample rate and options.
 */
export function logMelSpectrogram(
  x: Float32Array | Float64Array,
  sampleRate: number,
  options: Partial<LogMelOptions> = {},
): { nFrames: number; nMel: number; data: Float32Array } {
  const o = { ...DEFAULT_LOG_MEL, ...options };
  const nFrames = Math.max(0, Math.round((x.length / sampleRate) * o.fps));
  const plan = logMelPlan(sampleRate, o);
  const data = new Float32Array(nFrames * o.nMel);
  const centre = (k: number) => Math.round((k / o.fps) * sampleRate);
  // The WebAssembly kernel (log-mel-kernel.ts) gives the same band powers, chunk by chunk.
  const chunk = Math.min(KERNEL_CHUNK_FRAMES, nFrames);
  const starts = new Int32Array(chunk);
  const powers = new Float64Array(chunk * o.nMel);
  for (let k0 = 0; k0 < nFrames; k0 += chunk) {
    const n = Math.min(chunk, nFrames - k0);
    const st = n === chunk ? starts : starts.subarray(0, n);
    for (let i = 0; i < n; i++) st[i] = centre(k0 + i) - plan.halfWin;
    if (!kernelBandPowers(plan, x, st, powers)) {
      for (let k = k0; k < nFrames; k++) logMelFrame(plan, x, centre(k), data, k * o.nMel);
      break;
    }
    for (let i = 0; i < n * o.nMel; i++) data[k0 * o.nMel + i] = levelDb(plan, powers[i]);
  }
  return { nFrames, nMel: o.nMel, data };
}

/** dB re 4e-10 of a band power sum (Parseval-scaled), floored. */
function levelDb(plan: LogMelPlan, p: number): number {
  return 10 * Math.log10(Math.max(p * plan.scale, plan.powerFloor) / 4e-10);
}

/** The nMel levels of the frame centred at sample `centre`, into out[at ..]. */
function logMelFrame(
  plan: LogMelPlan,
  x: Float32Array | Float64Array,
  centre: number,
  out: Float32Array,
  at: number,
): void {
  const { winLen, win, frame, power, first, off, weights, nMel } = plan;
  const start = centre - plan.halfWin;
  if (start >= 0 && start + winLen <= x.length) {
    for (let i = 0; i < winLen; i++) frame[i] = x[start + i] * win[i];
  } else {
    for (let i = 0; i < winLen; i++) {
      const j = start + i;
      frame[i] = j >= 0 && j < x.length ? x[j] * win[i] : 0;
    }
  }
  plan.fft.power(frame, power);
  for (let b = 0; b < nMel; b++) {
    const f = first[b] - off[b];
    let p = 0;
    for (let i = off[b], e = off[b + 1]; i < e; i++) p += weights[i] * power[f + i];
    out[at + b] = levelDb(plan, p);
  }
}

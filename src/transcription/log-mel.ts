/**
 * Log-mel spectrogram on the feature grid (frame k centred at k / fps, as extractFeatures),
 * on the analysis part's real FFT (src/analysis/fft.ts, used read-only).
 *
 * Band powers are scaled so that they are mean-square contributions (Parseval), i.e. the same
 * sound gives the same band levels at any sample rate once the band lies below Nyquist; levels
 * are in dB re 4e-10 (Praat's intensity reference, ../shared/algorithms.md 6.2), floored at
 * `floorDb` (default 0 dB), which also covers digital silence.
 */

import { realFft } from '../analysis/fft.ts';
import { FPS } from '../core/streams.ts';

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

/**
 * Log-mel levels in dB, frame-major: out[k * nMel + b]. nFrames = round(duration * fps), the
 * grid of extractFeatures. Bands above Nyquist (low sample rates) sit at the 0 dB floor.
 */
export function logMelSpectrogram(
  x: Float32Array | Float64Array,
  sampleRate: number,
  options: Partial<LogMelOptions> = {},
): { nFrames: number; nMel: number; data: Float32Array } {
  const o = { ...DEFAULT_LOG_MEL, ...options };
  const nFrames = Math.max(0, Math.round((x.length / sampleRate) * o.fps));
  const winLen = Math.max(2, Math.round(o.windowSeconds * sampleRate));
  let nFft = 4;
  while (nFft < winLen) nFft <<= 1;
  const fft = realFft(nFft);
  const win = new Float64Array(winLen);
  let sumW2 = 0;
  for (let i = 0; i < winLen; i++) {
    win[i] = 0.5 - 0.5 * Math.cos((2 * Math.PI * (i + 0.5)) / winLen);
    sumW2 += win[i] * win[i];
  }
  const bands = melFilterbank(nFft, sampleRate, o.nMel, o.fMin, o.fMax);
  const scale = 2 / (nFft * sumW2);
  const powerFloor = 4e-10 * 10 ** (o.floorDb / 10);
  const frame = new Float64Array(nFft);
  const re = new Float64Array(nFft / 2 + 1);
  const im = new Float64Array(nFft / 2 + 1);
  const data = new Float32Array(nFrames * o.nMel);
  const halfWin = Math.floor(winLen / 2);
  for (let k = 0; k < nFrames; k++) {
    const start = Math.round((k / o.fps) * sampleRate) - halfWin;
    frame.fill(0);
    for (let i = 0; i < winLen; i++) {
      const j = start + i;
      if (j >= 0 && j < x.length) frame[i] = x[j] * win[i];
    }
    fft.forward(frame, re, im);
    for (let b = 0; b < o.nMel; b++) {
      const { first, weights } = bands[b];
      let p = 0;
      for (let i = 0; i < weights.length; i++) {
        const kk = first + i;
        p += weights[i] * (re[kk] * re[kk] + im[kk] * im[kk]);
      }
      data[k * o.nMel + b] = 10 * Math.log10(Math.max(p * scale, powerFloor) / 4e-10);
    }
  }
  return { nFrames, nMel: o.nMel, data };
}

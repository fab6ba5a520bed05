/**
 * The log-mel front end as first written (one full real FFT per frame, the whole frame buffer
 * cleared and windowed with bounds checks, band sums straight from re/im): the reference the
 * faster src/transcription/log-mel.ts is checked against.
 */
import { realFft } from '../../src/analysis/fft.ts';
import { DEFAULT_LOG_MEL, type LogMelOptions, melFilterbank } from '../../src/transcription/log-mel.ts';

export function referenceLogMel(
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

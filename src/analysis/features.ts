import type { AudioData, AudioFeatures } from '../core/types.ts';
import { FPS } from '../core/streams.ts';

/**
 * The feature interface every consumer uses (training, synthesis, the page, the worker):
 * audio in, pitch (Hz, 0 = unvoiced) and energy (dB) at 125 fps on the motion grid k / 125 s out.
 *
 * Interim implementation, to be replaced by the Praat-exact analysis (issue 6) behind the same
 * signature: energy = 10 log10(mean square / 4e-10) over a 32 ms Hann-weighted window (Praat's
 * reference pressure, ../shared/algorithms.md 6.2); pitch = the lag of the highest normalised
 * autocorrelation peak in 75-600 Hz, voiced when that peak exceeds 0.45 and the frame is within
 * 30 dB of the loudest frame.
 */
export interface FeatureOptions {
  fps?: number;
  pitchFloor?: number;
  pitchCeiling?: number;
}

export function mixToMono(audio: AudioData): Float32Array {
  const { channels } = audio;
  if (channels.length === 1) return channels[0];
  const n = channels[0].length;
  const out = new Float32Array(n);
  for (const ch of channels) for (let i = 0; i < n; i++) out[i] += ch[i] / channels.length;
  return out;
}

export function extractFeatures(audio: AudioData, options: FeatureOptions = {}): AudioFeatures {
  const fps = options.fps ?? FPS;
  const floor = options.pitchFloor ?? 75;
  const ceiling = Math.min(options.pitchCeiling ?? 600, audio.sampleRate / 2);
  const x = mixToMono(audio);
  const fs = audio.sampleRate;
  const nFrames = Math.max(0, Math.round((x.length / fs) * fps));
  const pitchHz = new Float64Array(nFrames);
  const energyDb = new Float64Array(nFrames);
  const half = Math.round(0.016 * fs);
  const minLag = Math.floor(fs / ceiling);
  const maxLag = Math.ceil(fs / floor);
  const acHalf = Math.max(half, maxLag);
  for (let k = 0; k < nFrames; k++) {
    const c = Math.round((k / fps) * fs);
    let sw = 0;
    let sx = 0;
    for (let i = -half; i <= half; i++) {
      const j = c + i;
      if (j < 0 || j >= x.length) continue;
      const w = 0.5 + 0.5 * Math.cos((Math.PI * i) / (half + 1));
      sw += w;
      sx += w * x[j] * x[j];
    }
    const ms = sw > 0 ? sx / sw : 0;
    energyDb[k] = ms / 4e-10 < 1e-30 ? -300 : 10 * Math.log10(ms / 4e-10);
  }
  let maxDb = -300;
  for (let k = 0; k < nFrames; k++) maxDb = Math.max(maxDb, energyDb[k]);
  for (let k = 0; k < nFrames; k++) {
    if (energyDb[k] < maxDb - 30) continue;
    const c = Math.round((k / fps) * fs);
    const lo = Math.max(0, c - acHalf);
    const hi = Math.min(x.length, c + acHalf);
    let e0 = 0;
    for (let j = lo; j < hi; j++) e0 += x[j] * x[j];
    if (e0 <= 0) continue;
    let best = 0;
    let bestLag = 0;
    for (let lag = minLag; lag <= maxLag && lag < hi - lo; lag++) {
      let r = 0;
      let ea = 0;
      let eb = 0;
      for (let j = lo; j + lag < hi; j++) {
        r += x[j] * x[j + lag];
        ea += x[j] * x[j];
        eb += x[j + lag] * x[j + lag];
      }
      const nr = r / Math.sqrt(ea * eb + 1e-30);
      if (nr > best) {
        best = nr;
        bestLag = lag;
      }
    }
    if (best > 0.45 && bestLag > 0) pitchHz[k] = fs / bestLag;
  }
  return { fps, pitchHz, energyDb };
}

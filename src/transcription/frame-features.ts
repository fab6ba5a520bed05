/**
 * Frame features for the pseudo-phoneme classifier, on the 125 fps feature grid (frame k at
 * k / 125 s, the grid of extractFeatures and of the motion; 8 ms hop).
 *
 * Per frame ("base", BASE_DIM = 44): 20 log-mel levels and the Praat-style energy, both in dB
 * relative to the recording's reference level (so microphone gain does not matter), voicing
 * (0/1), log2(F0 / 300 Hz) when voiced (else 0), and the deltas (regression over +-2 frames) of
 * the 20 mel levels and of the energy. The classifier input stacks the full base vector of the
 * centre frame with the 23 static values at offsets -10, -5, -2, +2, +5, +10 frames (+-80 ms),
 * INPUT_DIM = 44 + 6 * 23 = 182.
 *
 * Reference level: the 95th percentile of the frame energies, but never below 50 dB (an RMS of
 * 6e-3, about -44 dBFS), so that a silent or near-silent recording stays quiet instead of being
 * normalised up to loud (the simulated corpus: references 57-77 dB, its noise floor 24 dB).
 */
import { extractFeatures, mixToMono } from '../analysis/features.ts';
import type { AudioData, AudioFeatures } from '../core/types.ts';
import { logMelSpectrogram } from './log-mel.ts';

export const FEATURE_FPS = 125;
export const N_MEL = 20;
/** Static values per frame: mel levels, energy, voicing, log pitch. */
export const STATIC_DIM = N_MEL + 3;
/** Static values plus deltas of the mel levels and of the energy. */
export const BASE_DIM = STATIC_DIM + N_MEL + 1;
export const CONTEXT_OFFSETS: readonly number[] = [-10, -5, -2, 2, 5, 10];
export const INPUT_DIM = BASE_DIM + CONTEXT_OFFSETS.length * STATIC_DIM;

const MIN_REFERENCE_DB = 50;
const FLOOR_REL_DB = -60;
const DELTA_SPAN = 2;

export interface BaseFeatures {
  nFrames: number;
  /** nFrames x BASE_DIM, frame-major. */
  data: Float32Array;
  /** The pitch and energy the features were made from (same grid). */
  acoustic: AudioFeatures;
  referenceDb: number;
}

export function referenceLevel(energyDb: ArrayLike<number>): number {
  const v = Array.from(energyDb)
    .filter(Number.isFinite)
    .sort((a, b) => a - b);
  if (v.length === 0) return MIN_REFERENCE_DB;
  return Math.max(MIN_REFERENCE_DB, v[Math.min(v.length - 1, Math.floor(0.95 * v.length))]);
}

/**
 * Base features of a recording. `acoustic` may be passed when the caller already ran
 * extractFeatures on the same audio at 125 fps (it is the expensive part).
 */
export function baseFeatures(audio: AudioData, acoustic?: AudioFeatures): BaseFeatures {
  const x = mixToMono(audio);
  const feats = acoustic ?? extractFeatures(audio, { fps: FEATURE_FPS });
  if (feats.fps !== FEATURE_FPS)
    throw new RangeError(`features must be at ${FEATURE_FPS} fps, got ${feats.fps}`);
  const mel = logMelSpectrogram(x, audio.sampleRate, { fps: FEATURE_FPS, nMel: N_MEL });
  const nFrames = Math.min(mel.nFrames, feats.energyDb.length, feats.pitchHz.length);
  const ref = referenceLevel(feats.energyDb.subarray(0, nFrames));
  const data = new Float32Array(nFrames * BASE_DIM);
  const rel = (db: number): number => (Number.isFinite(db) ? Math.max(FLOOR_REL_DB, db - ref) : FLOOR_REL_DB);
  for (let k = 0; k < nFrames; k++) {
    const o = k * BASE_DIM;
    for (let b = 0; b < N_MEL; b++) data[o + b] = rel(mel.data[k * N_MEL + b]);
    data[o + N_MEL] = rel(feats.energyDb[k]);
    const f0 = feats.pitchHz[k];
    const voiced = Number.isFinite(f0) && f0 > 0;
    data[o + N_MEL + 1] = voiced ? 1 : 0;
    data[o + N_MEL + 2] = voiced ? Math.log2(f0 / 300) : 0;
  }
  // Deltas by linear regression over +-DELTA_SPAN frames, edges clamped.
  let norm = 0;
  for (let d = 1; d <= DELTA_SPAN; d++) norm += 2 * d * d;
  for (let k = 0; k < nFrames; k++) {
    const o = k * BASE_DIM + STATIC_DIM;
    for (let j = 0; j <= N_MEL; j++) {
      let s = 0;
      for (let d = 1; d <= DELTA_SPAN; d++) {
        const a = Math.min(nFrames - 1, k + d) * BASE_DIM + j;
        const b = Math.max(0, k - d) * BASE_DIM + j;
        s += d * (data[a] - data[b]);
      }
      data[o + j] = s / norm;
    }
  }
  return { nFrames, data, acoustic: feats, referenceDb: ref };
}

/** Writes the classifier input of frame t (INPUT_DIM values) into out at outOffset. */
export function stackFrame(
  base: Float32Array,
  nFrames: number,
  t: number,
  out: Float32Array,
  outOffset: number,
): void {
  const c = t * BASE_DIM;
  for (let j = 0; j < BASE_DIM; j++) out[outOffset + j] = base[c + j];
  let p = outOffset + BASE_DIM;
  for (const off of CONTEXT_OFFSETS) {
    const s = Math.min(nFrames - 1, Math.max(0, t + off)) * BASE_DIM;
    for (let j = 0; j < STATIC_DIM; j++) out[p++] = base[s + j];
  }
}

/** The whole input matrix (nFrames x INPUT_DIM). */
export function stackAll(base: BaseFeatures): Float32Array {
  const out = new Float32Array(base.nFrames * INPUT_DIM);
  for (let t = 0; t < base.nFrames; t++) stackFrame(base.data, base.nFrames, t, out, t * INPUT_DIM);
  return out;
}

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
 * Reference level: the 95th percentile of the frame energies, but never below 35 dB (an RMS of
 * 1.1e-3, about -59 dBFS), so that a silent or near-silent recording stays quiet instead of being
 * normalised up to loud (the simulated corpus: references 57-77 dB, its noise floor 24 dB; the
 * floor is low enough that a real laugh recorded 20 dB quieter, references from about 55 dB,
 * keeps the same relative levels).
 */
import { type AnalysisRecord, currentAnalysisRecord } from '../analysis/analysis-record.ts';
import { extractFeatures, mixToMono } from '../analysis/features.ts';
import type { AudioData, AudioFeatures } from '../core/types.ts';
import { DEFAULT_LOG_MEL, logMelSpectrogram } from './log-mel.ts';
import { FPS } from '../core/streams.ts';

export const FEATURE_FPS = FPS;
export const N_MEL = 20;
/** Static values per frame: mel levels, energy, voicing, log pitch. */
export const STATIC_DIM = N_MEL + 3;
/** Static values plus deltas of the mel levels and of the energy. */
export const BASE_DIM = STATIC_DIM + N_MEL + 1;
export const CONTEXT_OFFSETS: readonly number[] = [-10, -5, -2, 2, 5, 10];
export const INPUT_DIM = BASE_DIM + CONTEXT_OFFSETS.length * STATIC_DIM;

/**
 * Version of what the frame features compute beyond the recorded numbers (reference level, deltas,
 * stacking): raise it when such a change makes trained phone models stale.
 */
export const FRAME_FEATURE_VERSION = 1;

/**
 * The analysis a phone model's input is made with (analysis-record.ts): the pitch and energy
 * analysis plus the frame features. Stored in the sidecar, checked when a model loads.
 */
export function phoneAnalysisRecord(): AnalysisRecord {
  return {
    ...currentAnalysisRecord(),
    frames: {
      version: FRAME_FEATURE_VERSION,
      nMel: N_MEL,
      melWindowSeconds: DEFAULT_LOG_MEL.windowSeconds,
      melFMin: DEFAULT_LOG_MEL.fMin,
      melFMax: DEFAULT_LOG_MEL.fMax,
      contextOffsets: CONTEXT_OFFSETS.join(' '),
    },
  };
}

const MIN_REFERENCE_DB = 35;
const FLOOR_REL_DB = -60;
const MEL_FLOOR_DB = MIN_REFERENCE_DB + FLOOR_REL_DB - 5;
const DELTA_SPAN = 2;

/** Per-recording options of the features, stored in the model's sidecar (default: all off). */
export interface FeatureOptions {
  /**
   * Mel mean normalisation (CMN): each mel band minus its mean over the recording's active frames
   * (within ACTIVE_REL_DB of the reference), which removes a fixed channel colouring (microphone,
   * room, codec) and part of the speaker's spectral envelope. The energy keeps the level.
   */
  melMeanNormalisation?: boolean;
  /**
   * Log pitch relative to the recording's median voiced F0 instead of to 300 Hz: a speaker
   * normalisation (a low male laugh and a high female one give the same contour values).
   */
  pitchRelativeToRecording?: boolean;
}

const ACTIVE_REL_DB = 40;

export interface BaseFeatures {
  nFrames: number;
  /** nFrames x BASE_DIM, frame-major. */
  data: Float32Array;
  /** The pitch and energy the features were made from (same grid). */
  acoustic: AudioFeatures;
  referenceDb: number;
  /** The 95th percentile of the energy before the 35 dB floor. */
  rawReferenceDb: number;
}

/** 95th percentile of the finite energies (-Infinity when there are none). */
export function rawReferenceLevel(energyDb: ArrayLike<number>): number {
  const v = Array.from(energyDb)
    .filter(Number.isFinite)
    .sort((a, b) => a - b);
  if (v.length === 0) return Number.NEGATIVE_INFINITY;
  return v[Math.min(v.length - 1, Math.floor(0.95 * v.length))];
}

export function referenceLevel(energyDb: ArrayLike<number>): number {
  return Math.max(MIN_REFERENCE_DB, rawReferenceLevel(energyDb));
}

/** Median F0 of the voiced frames among the first n (300 Hz when none is voiced). */
function medianVoicedF0(pitchHz: ArrayLike<number>, n: number): number {
  const v: number[] = [];
  for (let k = 0; k < n; k++) if (Number.isFinite(pitchHz[k]) && pitchHz[k] > 0) v.push(pitchHz[k]);
  if (v.length === 0) return 300;
  v.sort((a, b) => a - b);
  return v[v.length >> 1];
}

/**
 * A signal the analysis has already validated and mixed to mono, with its pitch and energy at
 * 125 fps: an AudioAnalysis (src/analysis/features.ts analyseAudio) is one.
 */
export interface AnalysedSignal {
  sampleRate: number;
  mono: Float32Array | Float64Array;
  features: AudioFeatures;
}

/**
 * Base features of a recording. `acoustic` may be passed when the caller already ran
 * extractFeatures on the same audio at 125 fps (it is the expensive part).
 */
export function baseFeatures(
  audio: AudioData,
  acoustic?: AudioFeatures,
  options: FeatureOptions = {},
): BaseFeatures {
  const features = acoustic ?? extractFeatures(audio, { fps: FEATURE_FPS });
  return baseFeaturesOfSignal({ sampleRate: audio.sampleRate, mono: mixToMono(audio), features }, options);
}

/** Base features of an analysed signal (no second check or mix of the audio). */
export function baseFeaturesOfSignal(signal: AnalysedSignal, options: FeatureOptions = {}): BaseFeatures {
  const x = signal.mono;
  const feats = signal.features;
  if (feats.fps !== FEATURE_FPS)
    throw new RangeError(`features must be at ${FEATURE_FPS} fps, got ${feats.fps}`);
  // Floor far below any reference (>= 35 dB) minus FLOOR_REL_DB, so that only the relative floor
  // acts and a quieter copy of a recording gives the same relative levels.
  const mel = logMelSpectrogram(x, signal.sampleRate, {
    fps: FEATURE_FPS,
    nMel: N_MEL,
    floorDb: MEL_FLOOR_DB,
  });
  const nFrames = Math.min(mel.nFrames, feats.energyDb.length, feats.pitchHz.length);
  const rawRef = rawReferenceLevel(feats.energyDb.subarray(0, nFrames));
  const ref = Math.max(MIN_REFERENCE_DB, rawRef);
  const data = new Float32Array(nFrames * BASE_DIM);
  const pitchRef = options.pitchRelativeToRecording ? medianVoicedF0(feats.pitchHz, nFrames) : 300;
  const rel = (db: number): number => (Number.isFinite(db) ? Math.max(FLOOR_REL_DB, db - ref) : FLOOR_REL_DB);
  for (let k = 0; k < nFrames; k++) {
    const o = k * BASE_DIM;
    for (let b = 0; b < N_MEL; b++) data[o + b] = rel(mel.data[k * N_MEL + b]);
    data[o + N_MEL] = rel(feats.energyDb[k]);
    const f0 = feats.pitchHz[k];
    const voiced = Number.isFinite(f0) && f0 > 0;
    data[o + N_MEL + 1] = voiced ? 1 : 0;
    data[o + N_MEL + 2] = voiced ? Math.log2(f0 / pitchRef) : 0;
  }
  if (options.melMeanNormalisation) {
    const mean = new Float64Array(N_MEL);
    let n = 0;
    for (let k = 0; k < nFrames; k++) {
      if (!(feats.energyDb[k] > ref - ACTIVE_REL_DB)) continue;
      for (let b = 0; b < N_MEL; b++) mean[b] += data[k * BASE_DIM + b];
      n++;
    }
    // Too few active frames for a stable mean (under 80 ms): leave the levels as they are.
    if (n >= 10)
      for (let k = 0; k < nFrames; k++) for (let b = 0; b < N_MEL; b++) data[k * BASE_DIM + b] -= mean[b] / n;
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
  return { nFrames, data, acoustic: feats, referenceDb: ref, rawReferenceDb: rawRef };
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

/**
 * Automatic pseudo-phoneme transcription (the paper's input): audio -> frame features
 * at 125 fps -> ONNX frame classifier (onnxruntime-web) -> duration-aware Viterbi -> phone
 * segments -> low/high intensity per phone. DOM-free: the same code runs in Node, a worker and
 * the page.
 *
 * Segment times: frame k sits at k / 125 s; a segment of frames [a, b) spans
 * [(a - 0.5) / 125, (b - 0.5) / 125), the first starting at 0 and the last ending at the audio's end.
 */
import { validateAudio } from '../analysis/features.ts';
import { FormatError } from '../core/errors.ts';
import type { Phone } from '../core/phonemes.ts';
import type { AudioData, AudioFeatures, PhoneSegment } from '../core/types.ts';
import { writeLaughTextGrid } from '../formats/laugh-textgrid.ts';
import type { TextGridFormat } from '../formats/textgrid.ts';
import { type DecodeOptions, decodeSegments, type FrameSegment } from './duration-viterbi.ts';
import {
  type AnalysedSignal,
  type BaseFeatures,
  baseFeatures,
  baseFeaturesOfSignal,
  FEATURE_FPS,
  INPUT_DIM,
  stackFrame,
} from './frame-features.ts';
import { intensityContextOf, predictIntensity, segmentIntensityFeatures } from './intensity.ts';
import type { PhoneModel } from './phone-model.ts';

export interface TranscribeOptions {
  /**
   * The analysis of this audio (analyseAudio at 125 fps, or any validated mono signal with its
   * features): its signal and features are used as they are, the audio is not checked or mixed again.
   */
  analysis?: AnalysedSignal;
  /** Pitch and energy at 125 fps already computed for this audio (extractFeatures), to reuse. */
  acoustic?: AudioFeatures;
  /** Overrides of the decoder weights stored in the model. */
  decode?: DecodeOptions;
  /** Name used in error messages (e.g. the file name). */
  name?: string;
  /**
   * dB added to the absolute energy (`energyAbs`) seen by the intensity model, for models that use
   * it (the first shipped model did; the current one judges intensity relative to the recording
   * and ignores this). It does not affect the phones.
   */
  intensityGainDb?: number;
}

/** How sure the classifier was of one phone (means over the segment's frames). */
export interface PhoneScore {
  /** Mean posterior of the phone's own label, in [0, 1]. */
  confidence: number;
  /** Lowest frame posterior of its label inside the segment. */
  minConfidence: number;
  /** Mean posterior of every class (classifier label order), summing to 1. */
  posterior: Partial<Record<Phone, number>>;
}

export interface TranscriptionDetail {
  segments: PhoneSegment[];
  /** One score per segment, in the same order. */
  scores: PhoneScore[];
  /** Per frame (125 fps): the posterior of the label the decoder chose there. */
  frameConfidence: Float32Array;
  /** Frame segments before the conversion to seconds (classifier label indices). */
  frameSegments: FrameSegment[];
  /** nFrames x nClasses class probabilities. */
  posteriors: Float32Array;
  nFrames: number;
  features: BaseFeatures;
  duration: number;
}

/**
 * Silence gate, relative to the recording so that its gain does not matter: frames more than
 * SILENCE_GATE_REL_DB below the recording's reference level (frame-features.ts; at least 35 dB)
 * are silence whatever the classifier says, and so is a whole recording whose reference is under
 * QUIET_RECORDING_DB (RMS 6e-4, about -70 dBFS at full scale 1: nothing there to transcribe).
 * The simulated corpus' noise floor (24 dB) sits 33-53 dB below its references (57-77 dB); real
 * room noise in ../shared/real-laughs 35-65 dB below.
 */
export const SILENCE_GATE_REL_DB = 45;
const QUIET_RECORDING_DB = 30;

/** The gate's level (dB): frames whose energy is not at or above it are silence. */
function silenceGateDb(f: BaseFeatures): number {
  return f.rawReferenceDb < QUIET_RECORDING_DB
    ? Number.POSITIVE_INFINITY
    : f.referenceDb - SILENCE_GATE_REL_DB;
}

export function gateSilence(post: Float32Array, f: BaseFeatures, sil: number, K: number): void {
  if (sil < 0) return;
  const e = f.acoustic.energyDb;
  const gate = silenceGateDb(f);
  for (let t = 0; t < f.nFrames; t++) {
    if (e[t] >= gate) continue;
    for (let j = 0; j < K; j++) post[t * K + j] = j === sil ? 1 - 1e-6 * (K - 1) : 1e-6;
  }
}

/** The frames the gate leaves to the classifier (all of them when there is no `sil` label). */
function ungatedFrames(f: BaseFeatures, sil: number): Int32Array {
  const e = f.acoustic.energyDb;
  const gate = sil < 0 ? Number.NEGATIVE_INFINITY : silenceGateDb(f);
  const rows: number[] = [];
  for (let t = 0; t < f.nFrames; t++) if (sil < 0 || e[t] >= gate) rows.push(t);
  return Int32Array.from(rows);
}

/**
 * Class probabilities of every frame: the classifier runs only on the frames the silence gate
 * leaves (the gate overwrites the others' rows anyway), each row stacked and normalised in one go.
 */
async function framePosteriors(
  model: PhoneModel,
  features: BaseFeatures,
  sil: number,
): Promise<Float32Array> {
  const s = model.sidecar;
  const D = s.inputDim;
  const K = s.labels.length;
  const T = features.nFrames;
  const rows = ungatedFrames(features, sil);
  const x = new Float32Array(rows.length * D);
  const mean = Float64Array.from(s.featureMean);
  const sd = Float64Array.from(s.featureSd);
  for (let r = 0; r < rows.length; r++) {
    const o = r * D;
    stackFrame(features.data, T, rows[r], x, o);
    for (let j = 0; j < D; j++) x[o + j] = (x[o + j] - mean[j]) / sd[j];
  }
  const posteriors = new Float32Array(T * K);
  if (rows.length > 0) {
    const p = await model.classifier.predict(x, rows.length);
    for (let r = 0; r < rows.length; r++) posteriors.set(p.subarray(r * K, (r + 1) * K), rows[r] * K);
  }
  gateSilence(posteriors, features, sil, K);
  return posteriors;
}

export function frameSegmentsToSeconds(
  segs: readonly FrameSegment[],
  nFrames: number,
  duration: number,
  labels: PhoneSegment['label'][],
) {
  return segs.map((s) => ({
    label: labels[s.label],
    start: s.start === 0 ? 0 : (s.start - 0.5) / FEATURE_FPS,
    end: s.end >= nFrames ? duration : (s.end - 0.5) / FEATURE_FPS,
  }));
}

export async function transcribeDetailed(
  audio: AudioData,
  model: PhoneModel,
  options: TranscribeOptions = {},
): Promise<TranscriptionDetail> {
  const s = model.sidecar;
  if (s.inputDim !== INPUT_DIM)
    throw new FormatError('phones.json', '$.inputDim', `${INPUT_DIM}`, `${s.inputDim}`);
  let features: BaseFeatures;
  let duration: number;
  if (options.analysis) {
    features = baseFeaturesOfSignal(options.analysis, s.featureOptions);
    duration = options.analysis.mono.length / options.analysis.sampleRate;
  } else {
    validateAudio(audio, options.name);
    features = baseFeatures(audio, options.acoustic, s.featureOptions);
    duration = audio.channels[0].length / audio.sampleRate;
  }
  const T = features.nFrames;
  let posteriors: Float32Array = new Float32Array(0);
  let frameSegments: FrameSegment[] = [];
  if (T > 0) {
    posteriors = await framePosteriors(model, features, s.labels.indexOf('sil'));
    frameSegments = decodeSegments(posteriors, T, s.segmentModel, { ...s.decode, ...options.decode });
  }
  const silIndex = s.labels.indexOf('sil');
  if (frameSegments.length === 0 && duration > 0) frameSegments = [{ label: silIndex, start: 0, end: T }];
  const ctx = intensityContextOf(features, options.intensityGainDb ?? 0);
  const timed = frameSegmentsToSeconds(frameSegments, T, duration, s.labels);
  const segments: PhoneSegment[] = timed.map((t, i) => {
    const fs = frameSegments[i];
    const intensity =
      t.label === 'sil'
        ? null
        : predictIntensity(s.intensity, segmentIntensityFeatures(ctx, fs.start, fs.end), fs.label);
    return { label: t.label, intensity, start: t.start, end: t.end };
  });
  const { scores, frameConfidence } = phoneScores(posteriors, T, frameSegments, s.labels);
  return { segments, scores, frameConfidence, frameSegments, posteriors, nFrames: T, features, duration };
}

/** Per-segment and per-frame confidence of a decoded transcription (posteriors T x labels). */
function phoneScores(
  posteriors: Float32Array,
  T: number,
  frameSegments: readonly FrameSegment[],
  labels: readonly Phone[],
): { scores: PhoneScore[]; frameConfidence: Float32Array } {
  const K = labels.length;
  const frameConfidence = new Float32Array(T);
  const scores = frameSegments.map((seg) => {
    const mean = new Float64Array(K);
    let min = 1;
    const a = Math.max(0, seg.start);
    const b = Math.min(T, seg.end);
    for (let t = a; t < b; t++) {
      for (let j = 0; j < K; j++) mean[j] += posteriors[t * K + j];
      const c = posteriors[t * K + seg.label];
      frameConfidence[t] = c;
      if (c < min) min = c;
    }
    const n = Math.max(1, b - a);
    const posterior: Partial<Record<Phone, number>> = {};
    labels.forEach((l, j) => {
      posterior[l] = mean[j] / n;
    });
    return { confidence: b > a ? mean[seg.label] / n : 0, minConfidence: b > a ? min : 0, posterior };
  });
  return { scores, frameConfidence };
}

/**
 * Stretches (seconds) where the chosen label's frame posterior stays under `threshold` for at
 * least `minFrames` frames: the places worth a listen and a correction.
 */
export function lowConfidenceStretches(
  frameConfidence: Float32Array,
  threshold = 0.5,
  minFrames = 5,
): { start: number; end: number; meanConfidence: number }[] {
  const out: { start: number; end: number; meanConfidence: number }[] = [];
  let a = -1;
  let sum = 0;
  for (let t = 0; t <= frameConfidence.length; t++) {
    const low = t < frameConfidence.length && frameConfidence[t] < threshold;
    if (low) {
      if (a < 0) {
        a = t;
        sum = 0;
      }
      sum += frameConfidence[t];
    } else if (a >= 0) {
      if (t - a >= minFrames)
        out.push({
          start: Math.max(0, (a - 0.5) / FEATURE_FPS),
          end: (t - 0.5) / FEATURE_FPS,
          meanConfidence: sum / (t - a),
        });
      a = -1;
    }
  }
  return out;
}

/** Phone segments (seconds, gapless from 0 to the audio's end, adjacent repeats merged). */
export async function transcribe(
  audio: AudioData,
  model: PhoneModel,
  options: TranscribeOptions = {},
): Promise<PhoneSegment[]> {
  return (await transcribeDetailed(audio, model, options)).segments;
}

/** The transcription as a Praat TextGrid (tiers "phones" and "intensity"), to correct in Praat. */
export async function transcribeToTextGrid(
  audio: AudioData,
  model: PhoneModel,
  options: TranscribeOptions & { format?: TextGridFormat } = {},
): Promise<string> {
  const segments = await transcribe(audio, model, options);
  const xmax = options.analysis
    ? options.analysis.mono.length / options.analysis.sampleRate
    : audio.channels[0].length / audio.sampleRate;
  return writeLaughTextGrid(segments, { format: options.format, xmax });
}

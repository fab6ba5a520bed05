/**
 * Automatic pseudo-phoneme transcription (the paper's input, issue 6): audio -> frame features
 * at 125 fps -> ONNX frame classifier (onnxruntime-web) -> duration-aware Viterbi -> phone
 * segments -> low/high intensity per phone. DOM-free: the same code runs in Node, a worker and
 * the page.
 *
 * Segment times: frame k sits at k / 125 s; a segment of frames [a, b) spans
 * [(a - 0.5) / 125, (b - 0.5) / 125), the first starting at 0 and the last ending at the audio's end.
 */
import { FormatError } from '../core/errors.ts';
import type { AudioData, AudioFeatures, PhoneSegment } from '../core/types.ts';
import { writeLaughTextGrid } from '../formats/laugh-textgrid.ts';
import type { TextGridFormat } from '../formats/textgrid.ts';
import { type DecodeOptions, decodeSegments, type FrameSegment } from './duration-viterbi.ts';
import { type BaseFeatures, baseFeatures, FEATURE_FPS, INPUT_DIM, stackAll } from './frame-features.ts';
import { intensityContextOf, predictIntensity, segmentIntensityFeatures } from './intensity.ts';
import type { PhoneModel, PhoneModelSidecar } from './phone-model.ts';

export interface TranscribeOptions {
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

export interface TranscriptionDetail {
  segments: PhoneSegment[];
  /** Frame segments before the conversion to seconds (classifier label indices). */
  frameSegments: FrameSegment[];
  /** nFrames x nClasses class probabilities. */
  posteriors: Float32Array;
  nFrames: number;
  features: BaseFeatures;
  duration: number;
}

/** The sample rates the analysis accepts (as src/formats/wav.ts; not imported to keep wavefile out). */
const MIN_SAMPLE_RATE = 8000;
const MAX_SAMPLE_RATE = 192000;

/** Checks the audio is usable; throws FormatError otherwise. */
export function checkAudio(audio: AudioData, name = 'audio'): void {
  if (!audio || !Array.isArray(audio.channels) || audio.channels.length === 0) {
    throw new FormatError(name, 'channels', 'at least one channel of samples');
  }
  if (
    !Number.isFinite(audio.sampleRate) ||
    audio.sampleRate < MIN_SAMPLE_RATE ||
    audio.sampleRate > MAX_SAMPLE_RATE
  ) {
    throw new FormatError(
      name,
      'sampleRate',
      `a sample rate from ${MIN_SAMPLE_RATE} to ${MAX_SAMPLE_RATE} Hz`,
      String(audio.sampleRate),
    );
  }
  const n = audio.channels[0].length;
  audio.channels.forEach((ch, c) => {
    if (!(ch instanceof Float32Array)) throw new FormatError(name, `channel ${c}`, 'a Float32Array');
    if (ch.length !== n)
      throw new FormatError(name, `channel ${c}`, `${n} samples like channel 0`, `${ch.length}`);
    for (let i = 0; i < ch.length; i++) {
      if (!Number.isFinite(ch[i]))
        throw new FormatError(name, `channel ${c}, sample ${i}`, 'a finite sample value', String(ch[i]));
    }
  });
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
export const QUIET_RECORDING_DB = 30;

export function gateSilence(post: Float32Array, f: BaseFeatures, sil: number, K: number): void {
  if (sil < 0) return;
  const e = f.acoustic.energyDb;
  const gate =
    f.rawReferenceDb < QUIET_RECORDING_DB ? Number.POSITIVE_INFINITY : f.referenceDb - SILENCE_GATE_REL_DB;
  for (let t = 0; t < f.nFrames; t++) {
    if (e[t] >= gate) continue;
    for (let j = 0; j < K; j++) post[t * K + j] = j === sil ? 1 - 1e-6 * (K - 1) : 1e-6;
  }
}

function normalise(x: Float32Array, n: number, s: PhoneModelSidecar): void {
  const D = s.inputDim;
  for (let i = 0; i < n; i++) {
    const o = i * D;
    for (let j = 0; j < D; j++) x[o + j] = (x[o + j] - s.featureMean[j]) / s.featureSd[j];
  }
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
  checkAudio(audio, options.name);
  const s = model.sidecar;
  if (s.inputDim !== INPUT_DIM)
    throw new FormatError('phones.json', '$.inputDim', `${INPUT_DIM}`, `${s.inputDim}`);
  const duration = audio.channels[0].length / audio.sampleRate;
  const features = baseFeatures(audio, options.acoustic, s.featureOptions);
  const T = features.nFrames;
  const K = s.labels.length;
  let posteriors: Float32Array = new Float32Array(0);
  let frameSegments: FrameSegment[] = [];
  if (T > 0) {
    const x = stackAll(features);
    normalise(x, T, s);
    posteriors = await model.classifier.predict(x, T);
    gateSilence(posteriors, features, s.labels.indexOf('sil'), K);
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
  return { segments, frameSegments, posteriors, nFrames: T, features, duration };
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
  return writeLaughTextGrid(segments, {
    format: options.format,
    xmax: audio.channels[0].length / audio.sampleRate,
  });
}

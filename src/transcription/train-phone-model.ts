/**
 * Training the whole transcriber from transcribed episodes (any source: the simulated corpus, or
 * TextGrids corrected in Praat): frame features -> MLP (mlp-train.ts) -> segment model
 * (segment-model-fit.ts) -> decoder weights tuned on a validation split -> intensity model.
 * Everything is seeded; the same episodes and seed give the same model bytes.
 */
import { PHONES } from '../core/phonemes.ts';
import { Rng } from '../core/prng.ts';
import type { Episode, PhoneSegment } from '../core/types.ts';
import { DEFAULT_DECODE, type DecodeOptions, decodeSegments, type FrameSegment } from './duration-viterbi.ts';
import { frameLabels, poolScores, type TranscriptionScore } from './evaluate-transcription.ts';
import {
  BASE_DIM,
  type BaseFeatures,
  baseFeatures,
  CONTEXT_OFFSETS,
  FEATURE_FPS,
  type FeatureOptions,
  INPUT_DIM,
  N_MEL,
  phoneAnalysisRecord,
  STATIC_DIM,
  stackFrame,
} from './frame-features.ts';
import {
  fitIntensityModel,
  type IntensityModel,
  type IntensitySample,
  intensityContextOf,
  LEVEL_INVARIANT_INTENSITY_FEATURES,
  predictIntensity,
  segmentIntensityFeatures,
} from './intensity.ts';
import { type Mlp, mlpForward } from './mlp.ts';
import { DEFAULT_TRAIN, inverseSqrtFrequencyWeights, trainMlp } from './mlp-train.ts';
import { type PhoneModelSidecar, SIDECAR_FORMAT, SIDECAR_VERSION } from './phone-model.ts';
import { fitSegmentModel } from './segment-model-fit.ts';
import { frameSegmentsToSeconds, gateSilence } from './transcribe.ts';

export interface PhoneTrainOptions {
  seed: number;
  hidden: number[];
  epochs: number;
  /** Use every n-th frame for the MLP (neighbouring frames are nearly identical). */
  frameStride: number;
  /** Share of training episodes held back to pick the best epoch and tune the decoder. */
  validationShare: number;
  /** Intensity features (subset of INTENSITY_FEATURES). */
  intensityFeatures: string[];
  learningRate: number;
  /**
   * Channel augmentation: each training episode's mel levels get, with probability 1/2, a random
   * linear spectral tilt of up to +-this many dB between the lowest and highest band (a microphone
   * or room colours the spectrum; the simulated corpus has one channel). 0 = off.
   */
  tiltAugmentDb: number;
  /**
   * Per-recording feature options (stored in the sidecar). Episodes passed already prepared must
   * have been prepared with the same options.
   */
  featureOptions: FeatureOptions;
  /** Free-form description of the audio augmentation of the episodes given (stored in the sidecar). */
  audioAugmentation?: unknown;
  /**
   * Fine-tuning: start from this network and keep its input normalisation (e.g. the shipped model,
   * read with mlpFromOnnx and its sidecar), instead of a fresh one; `hidden` must match it.
   */
  init?: { mlp: Mlp; featureMean: ArrayLike<number>; featureSd: ArrayLike<number> };
  onProgress?: (message: string) => void;
}

const DEFAULT_PHONE_TRAIN: PhoneTrainOptions = {
  seed: 1,
  hidden: [64, 64],
  epochs: 12,
  frameStride: 2,
  validationShare: 0.15,
  intensityFeatures: [...LEVEL_INVARIANT_INTENSITY_FEATURES],
  learningRate: DEFAULT_TRAIN.learningRate,
  tiltAugmentDb: 6,
  featureOptions: { pitchRelativeToRecording: true },
};

/** Features and frame labels of one episode (the audio itself is not kept). */
export interface PreparedEpisode {
  episode: Pick<Episode, 'subject' | 'id' | 'phones'>;
  base: BaseFeatures;
  /** Class index per frame (PHONES order). */
  labels: Uint8Array;
  /** Reference segments on the frame grid. */
  frameSegments: FrameSegment[];
  duration: number;
  /**
   * Copies of one recording (the clean episode and its augmented versions) share a group, so the
   * validation split keeps them together. Default: subject/id.
   */
  group?: string;
}

const LABELS = [...PHONES];
const labelIndex = new Map<string, number>(LABELS.map((l, i) => [l, i]));

/** `acoustic`: extractFeatures of the same audio, when already known (e.g. from a cache). */
export function prepareEpisode(
  episode: Episode,
  acoustic?: BaseFeatures['acoustic'],
  group?: string,
  featureOptions: FeatureOptions = {},
): PreparedEpisode {
  const base = baseFeatures(episode.audio, acoustic, featureOptions);
  const duration = episode.audio.channels[0].length / episode.audio.sampleRate;
  const fl = frameLabels(episode.phones, base.nFrames, FEATURE_FPS);
  const labels = new Uint8Array(base.nFrames);
  fl.forEach((f, k) => {
    labels[k] = labelIndex.get(f.label) ?? 0;
  });
  const frameSegments: FrameSegment[] = [];
  for (let k = 0; k < labels.length; k++) {
    const last = frameSegments[frameSegments.length - 1];
    if (last && last.label === labels[k]) last.end = k + 1;
    else frameSegments.push({ label: labels[k], start: k, end: k + 1 });
  }
  return {
    episode: { subject: episode.subject, id: episode.id, phones: episode.phones },
    base,
    labels,
    frameSegments,
    duration,
    group,
  };
}

const groupOf = (e: PreparedEpisode): string => e.group ?? `${e.episode.subject}/${e.episode.id}`;

function buildSet(
  eps: PreparedEpisode[],
  stride: number,
  phase: number,
  tilt?: { maxDb: number; rng: Rng },
): { x: Float32Array; y: Uint8Array; n: number } {
  let n = 0;
  for (const e of eps) for (let t = phase % stride; t < e.base.nFrames; t += stride) n++;
  const x = new Float32Array(n * INPUT_DIM);
  const y = new Uint8Array(n);
  let i = 0;
  // Where the mel levels sit in a stacked vector: the centre frame, then each context frame.
  const melStarts = [0, ...CONTEXT_OFFSETS.map((_, c) => BASE_DIM + c * STATIC_DIM)];
  const bandTilt = new Float32Array(N_MEL);
  for (const e of eps) {
    const first = i;
    for (let t = phase % stride; t < e.base.nFrames; t += stride) {
      stackFrame(e.base.data, e.base.nFrames, t, x, i * INPUT_DIM);
      y[i++] = e.labels[t];
    }
    if (tilt && tilt.maxDb > 0 && tilt.rng.next() < 0.5) {
      // Linear in band index, zero mean over the bands: a colour change, not a level change.
      const slope = tilt.rng.uniform(-tilt.maxDb, tilt.maxDb);
      for (let b = 0; b < N_MEL; b++) bandTilt[b] = slope * (b / (N_MEL - 1) - 0.5);
      for (let r = first; r < i; r++)
        for (const m of melStarts) for (let b = 0; b < N_MEL; b++) x[r * INPUT_DIM + m + b] += bandTilt[b];
    }
  }
  return { x, y, n };
}

function normaliseSet(x: Float32Array, n: number, mean: Float64Array, sd: Float64Array): void {
  for (let i = 0; i < n; i++)
    for (let j = 0; j < INPUT_DIM; j++) x[i * INPUT_DIM + j] = (x[i * INPUT_DIM + j] - mean[j]) / sd[j];
}

/** Posteriors of one prepared episode with the TS forward pass (training-time only). */
function episodePosteriors(
  mlp: Mlp,
  e: PreparedEpisode,
  mean: ArrayLike<number>,
  sd: ArrayLike<number>,
): Float32Array {
  const T = e.base.nFrames;
  const x = new Float32Array(T * INPUT_DIM);
  for (let t = 0; t < T; t++) stackFrame(e.base.data, T, t, x, t * INPUT_DIM);
  for (let i = 0; i < T; i++)
    for (let j = 0; j < INPUT_DIM; j++) x[i * INPUT_DIM + j] = (x[i * INPUT_DIM + j] - mean[j]) / sd[j];
  const post = mlpForward(mlp, x, T);
  gateSilence(post, e.base, LABELS.indexOf('sil'), LABELS.length);
  return post;
}

/** Segments in seconds with intensity, from posteriors (the same steps as transcribe()). */
function segmentsFromPosteriors(
  post: Float32Array,
  e: PreparedEpisode,
  s: Pick<PhoneModelSidecar, 'segmentModel' | 'intensity' | 'labels'>,
  decode: DecodeOptions,
): PhoneSegment[] {
  const T = e.base.nFrames;
  const fsegs = T > 0 ? decodeSegments(post, T, s.segmentModel, decode) : [];
  const ctx = intensityContextOf(e.base);
  return frameSegmentsToSeconds(fsegs, T, e.duration, s.labels).map((t, i) => ({
    ...t,
    intensity:
      t.label === 'sil'
        ? null
        : predictIntensity(
            s.intensity,
            segmentIntensityFeatures(ctx, fsegs[i].start, fsegs[i].end),
            fsegs[i].label,
          ),
  }));
}

/** Intensity training samples: the reference non-silent segments with their acoustic summaries. */
export function intensitySamples(eps: PreparedEpisode[]): IntensitySample[] {
  const out: IntensitySample[] = [];
  for (const e of eps) {
    const ctx = intensityContextOf(e.base);
    for (const p of e.episode.phones) {
      if (p.label === 'sil' || p.end <= p.start) continue;
      const a = Math.max(0, Math.round(p.start * FEATURE_FPS));
      const b = Math.min(e.base.nFrames, Math.round(p.end * FEATURE_FPS));
      if (b <= a) continue;
      out.push({
        x: segmentIntensityFeatures(ctx, a, b),
        label: labelIndex.get(p.label) ?? 0,
        high: p.intensity === 'high',
      });
    }
  }
  return out;
}

export function intensityAccuracyOnReference(model: IntensityModel, samples: IntensitySample[]): number {
  if (samples.length === 0) return Number.NaN;
  let hit = 0;
  for (const s of samples) if ((predictIntensity(model, s.x, s.label) === 'high') === s.high) hit++;
  return hit / samples.length;
}

export interface TrainedPhoneModel {
  mlp: Mlp;
  sidecar: PhoneModelSidecar;
  validation: TranscriptionScore;
  seconds: number;
}

/** Objective for the decoder weights: frame accuracy + boundary F1 - phone error rate. */
const objective = (s: TranscriptionScore) => s.frameAccuracy + s.boundary.f1 - s.phoneErrorRate;

export function trainPhoneModel(
  episodes: readonly (Episode | PreparedEpisode)[],
  options: Partial<PhoneTrainOptions> = {},
): TrainedPhoneModel {
  const o = { ...DEFAULT_PHONE_TRAIN, ...options };
  const log = o.onProgress ?? (() => {});
  const t0 = performance.now();
  const rng = new Rng(o.seed);
  const prepared = episodes.map((e) =>
    'base' in e ? e : prepareEpisode(e, undefined, undefined, o.featureOptions),
  );
  // Validation split: a seeded shuffle of the recordings (all copies of one recording on one side).
  const groups = [...new Set(prepared.map(groupOf))];
  const order = groups.map((_, i) => i);
  const sr = rng.fork('split');
  for (let i = order.length - 1; i > 0; i--) {
    const j = sr.int(i + 1);
    [order[i], order[j]] = [order[j], order[i]];
  }
  const nVal = groups.length >= 4 ? Math.max(1, Math.round(o.validationShare * groups.length)) : 0;
  const valSet = new Set(order.slice(0, nVal).map((i) => groups[i]));
  const train = prepared.filter((e) => !valSet.has(groupOf(e)));
  const val = prepared.filter((e) => valSet.has(groupOf(e)));
  log(`features: ${prepared.length} episodes (${train.length} train, ${val.length} validation)`);

  const tr = buildSet(train, o.frameStride, 0, { maxDb: o.tiltAugmentDb, rng: rng.fork('tilt') });
  const mean = new Float64Array(INPUT_DIM);
  const sd = new Float64Array(INPUT_DIM);
  for (let i = 0; i < tr.n; i++)
    for (let j = 0; j < INPUT_DIM; j++) mean[j] += tr.x[i * INPUT_DIM + j] / tr.n;
  for (let i = 0; i < tr.n; i++)
    for (let j = 0; j < INPUT_DIM; j++) sd[j] += (tr.x[i * INPUT_DIM + j] - mean[j]) ** 2 / tr.n;
  for (let j = 0; j < INPUT_DIM; j++) sd[j] = Math.sqrt(sd[j]) > 1e-6 ? Math.sqrt(sd[j]) : 1;
  if (o.init) {
    // The network was trained on inputs normalised its way: keep that.
    mean.set(Array.from(o.init.featureMean));
    sd.set(Array.from(o.init.featureSd));
  }
  normaliseSet(tr.x, tr.n, mean, sd);
  const vs = buildSet(val, o.frameStride * 2, 1);
  normaliseSet(vs.x, vs.n, mean, sd);
  log(
    `MLP: ${tr.n} training frames, ${vs.n} validation frames, input ${INPUT_DIM}, hidden ${o.hidden.join('x')}`,
  );
  const { mlp } = trainMlp(
    { x: tr.x, y: tr.y, n: tr.n, dim: INPUT_DIM },
    {
      ...DEFAULT_TRAIN,
      hidden: o.hidden,
      epochs: o.epochs,
      learningRate: o.learningRate,
      nClasses: LABELS.length,
      init: o.init?.mlp,
      validation: vs.n > 0 ? { x: vs.x, y: vs.y, n: vs.n, dim: INPUT_DIM } : undefined,
      onEpoch: ({ epoch, loss, validationAccuracy }) =>
        log(
          `  epoch ${epoch + 1}/${o.epochs} loss ${loss.toFixed(4)} val balanced acc ${validationAccuracy?.toFixed(4) ?? '-'}`,
        ),
    },
    rng.fork('mlp'),
  );

  const segmentModel = fitSegmentModel(
    train.map((e) => e.frameSegments),
    LABELS.length,
  );
  // The network was trained with class weights, so its outputs estimate P(c | x) under the
  // weighted prior P_w(c) ~ count(c) w(c): that, not the raw frame prior, is what the decoder must
  // divide out to get scaled likelihoods (the raw priors come back through the HSMM).
  const weights = inverseSqrtFrequencyWeights(tr.y, LABELS.length);
  const counts = new Float64Array(LABELS.length);
  for (let i = 0; i < tr.n; i++) counts[tr.y[i]]++;
  let wTot = 0;
  for (let c = 0; c < LABELS.length; c++) wTot += counts[c] * weights[c];
  segmentModel.logPrior = Array.from(counts, (n, c) =>
    n > 0 && segmentModel.active[c] ? Math.log((n * weights[c]) / wTot) : Number.NEGATIVE_INFINITY,
  );
  const iSamples = intensitySamples(train);
  const intensity = fitIntensityModel(iSamples, LABELS.length, o.intensityFeatures);
  log(
    `intensity: ${iSamples.length} reference segments, train accuracy ${intensityAccuracyOnReference(intensity, iSamples).toFixed(4)}`,
  );

  // Decoder weights: a small grid on the validation episodes (or the training ones if too few).
  const tuneOn = val.length > 0 ? val : train.slice(0, 20);
  const posts = tuneOn.map((e) => episodePosteriors(mlp, e, mean, sd));
  const partial = { segmentModel, intensity, labels: LABELS };
  let bestDecode = { ...DEFAULT_DECODE };
  let bestScore: TranscriptionScore | null = null;
  for (const acousticScale of [0.3, 0.5, 0.7, 1]) {
    for (const durationWeight of [0.5, 1, 2]) {
      const decode = { acousticScale, durationWeight, transitionWeight: 1 };
      const score = poolScores(
        tuneOn.map((e, i) => ({
          ref: e.episode.phones,
          hyp: segmentsFromPosteriors(posts[i], e, partial, decode),
          duration: e.duration,
        })),
      );
      if (!bestScore || objective(score) > objective(bestScore)) {
        bestScore = score;
        bestDecode = decode;
      }
    }
  }
  log(
    `decoder: kappa ${bestDecode.acousticScale}, duration weight ${bestDecode.durationWeight}; validation frame acc ${bestScore?.frameAccuracy.toFixed(4)}, PER ${bestScore?.phoneErrorRate.toFixed(4)}, boundary F1 ${bestScore?.boundary.f1.toFixed(4)}`,
  );
  const seconds = (performance.now() - t0) / 1000;
  const sidecar: PhoneModelSidecar = {
    format: SIDECAR_FORMAT,
    version: SIDECAR_VERSION,
    fps: FEATURE_FPS,
    inputDim: INPUT_DIM,
    labels: LABELS,
    hidden: o.hidden,
    featureMean: Array.from(mean, (v) => Math.fround(v)),
    featureSd: Array.from(sd, (v) => Math.fround(v)),
    segmentModel,
    decode: bestDecode,
    intensity,
    featureOptions: o.featureOptions,
    analysis: phoneAnalysisRecord(),
    training: {
      seed: o.seed,
      episodes: prepared.length,
      trainEpisodes: train.length,
      validationEpisodes: val.length,
      trainFrames: tr.n,
      frameStride: o.frameStride,
      epochs: o.epochs,
      hidden: o.hidden,
      learningRate: o.learningRate,
      tiltAugmentDb: o.tiltAugmentDb,
      audioAugmentation: o.audioAugmentation ?? null,
      intensityFeatures: o.intensityFeatures,
      fineTunedFrom: o.init ? 'a given network (see the CLI record)' : null,
    },
  };
  return { mlp, sidecar, validation: bestScore as TranscriptionScore, seconds };
}

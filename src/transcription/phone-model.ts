/**
 * The shipped transcription model: the ONNX frame classifier (models/phones.onnx) plus a JSON
 * sidecar (models/phones.json) holding what the ONNX graph does not: feature normalisation,
 * label order, the decoder's segment model (durations, transitions), the intensity model and the
 * held-out metrics measured at training time. JSON has no -Infinity: impossible log
 * probabilities are stored as null.
 */
import { z } from 'zod';
import {
  type AnalysisCheck,
  type AnalysisRecord,
  analysisRecordSchema,
  checkAnalysisRecord,
} from '../analysis/analysis-record.ts';
import { FormatError } from '../core/errors.ts';
import { isPhone, type Phone } from '../core/phonemes.ts';
import { createOnnxClassifier, type FrameClassifier, type OrtModule } from './classifier.ts';
import type { DecodeOptions, SegmentModel } from './duration-viterbi.ts';
import { FEATURE_FPS, type FeatureOptions, INPUT_DIM, phoneAnalysisRecord } from './frame-features.ts';
import { INTENSITY_FEATURES, type IntensityModel } from './intensity.ts';

export const SIDECAR_FORMAT = 'laughmotion-phones';
export const SIDECAR_VERSION = 1;

export interface PhoneModelSidecar {
  format: typeof SIDECAR_FORMAT;
  version: number;
  fps: number;
  inputDim: number;
  /** Classifier output order. */
  labels: Phone[];
  hidden: number[];
  featureMean: number[];
  featureSd: number[];
  segmentModel: SegmentModel;
  decode: Required<DecodeOptions>;
  intensity: IntensityModel;
  /** Per-recording feature options (absent in models made before they existed: all off). */
  featureOptions?: FeatureOptions;
  /** The analysis its features were made with (phoneAnalysisRecord); absent in older models. */
  analysis?: AnalysisRecord;
  /** Free-form record of how it was trained and what it scored (not read back by the code). */
  training?: unknown;
  metrics?: unknown;
}

export interface PhoneModel {
  sidecar: PhoneModelSidecar;
  classifier: FrameClassifier;
}

const num = z.number().finite();
const logp = z.number().finite().nullable();
const sidecarSchema = z.object({
  format: z.literal(SIDECAR_FORMAT),
  version: z.literal(SIDECAR_VERSION),
  fps: z.literal(FEATURE_FPS),
  inputDim: z.literal(INPUT_DIM),
  labels: z.array(z.string().refine(isPhone, 'a phone label')).min(2),
  hidden: z.array(z.number().int().positive()),
  featureMean: z.array(num).length(INPUT_DIM),
  featureSd: z.array(z.number().finite().positive()).length(INPUT_DIM),
  segmentModel: z.object({
    nClasses: z.number().int().positive(),
    active: z.array(z.boolean()),
    logPrior: z.array(logp),
    logInitial: z.array(logp),
    logTransition: z.array(z.array(logp)),
    durations: z.array(
      z.object({
        minFrames: z.number().int().positive(),
        maxFrames: z.number().int().positive(),
        logMean: num,
        logSd: z.number().finite().positive(),
      }),
    ),
  }),
  decode: z.object({ acousticScale: num, durationWeight: num, transitionWeight: num }),
  intensity: z.object({
    features: z.array(z.enum(INTENSITY_FEATURES)),
    mean: z.array(num),
    sd: z.array(z.number().finite().positive()),
    weights: z.array(num),
    bias: z.array(num),
  }),
  featureOptions: z
    .object({
      melMeanNormalisation: z.boolean().optional(),
      pitchRelativeToRecording: z.boolean().optional(),
    })
    .strict()
    .optional(),
  analysis: analysisRecordSchema.optional(),
  training: z.unknown().optional(),
  metrics: z.unknown().optional(),
});

const toNull = (v: number): number | null => (Number.isFinite(v) ? v : null);
const fromNull = (v: number | null): number => (v === null ? Number.NEGATIVE_INFINITY : v);

/** JSON text of a sidecar (pretty-printed, -Infinity as null). */
export function serializeSidecar(s: PhoneModelSidecar): string {
  const sm = s.segmentModel;
  return `${JSON.stringify(
    {
      ...s,
      segmentModel: {
        ...sm,
        logPrior: sm.logPrior.map(toNull),
        logInitial: sm.logInitial.map(toNull),
        logTransition: sm.logTransition.map((r) => r.map(toNull)),
      },
    },
    null,
    1,
  )}\n`;
}

/** How a sidecar's recorded analysis settings compare with this code's. */
export function checkSidecarAnalysis(s: Pick<PhoneModelSidecar, 'analysis'>, file: string): AnalysisCheck {
  return checkAnalysisRecord(
    s.analysis,
    phoneAnalysisRecord(),
    file,
    'analysis',
    'retrain it (npm run train:phones)',
  );
}

export interface PhoneModelLoadOptions {
  /**
   * Told when the model's analysis settings differ from this code's in a way it still runs with, or
   * when it records none (then they are not checked). A difference that makes its input mean
   * something else (frame rate, feature versions) is a FormatError instead.
   */
  onWarning?: (message: string, check: AnalysisCheck) => void;
}

/**
 * Parses and checks a sidecar; problems are FormatErrors naming the JSON path, or the analysis
 * setting whose difference from this code's makes the model's results wrong.
 */
export function parseSidecar(
  input: string | unknown,
  file: string,
  options: PhoneModelLoadOptions = {},
): PhoneModelSidecar {
  let json: unknown = input;
  if (typeof input === 'string') {
    try {
      json = JSON.parse(input);
    } catch (e) {
      throw new FormatError(file, 'JSON text', 'valid JSON', (e as Error).message);
    }
  }
  const r = sidecarSchema.safeParse(json);
  if (!r.success) {
    const issue = r.error.issues[0];
    throw new FormatError(file, `$.${issue.path.join('.')}`, issue.message);
  }
  const d = r.data;
  const K = d.labels.length;
  const sm = d.segmentModel;
  const sizes: [string, number][] = [
    ['segmentModel.active', sm.active.length],
    ['segmentModel.logPrior', sm.logPrior.length],
    ['segmentModel.logInitial', sm.logInitial.length],
    ['segmentModel.logTransition', sm.logTransition.length],
    ['segmentModel.durations', sm.durations.length],
    ['intensity.bias', d.intensity.bias.length],
  ];
  if (sm.nClasses !== K)
    throw new FormatError(file, '$.segmentModel.nClasses', `${K} (one per label)`, `${sm.nClasses}`);
  for (const [where, n] of sizes)
    if (n !== K) throw new FormatError(file, `$.${where}`, `${K} entries`, `${n}`);
  sm.logTransition.forEach((row, i) => {
    if (row.length !== K)
      throw new FormatError(file, `$.segmentModel.logTransition.${i}`, `${K} entries`, `${row.length}`);
  });
  sm.durations.forEach((dd, i) => {
    if (dd.maxFrames < dd.minFrames) {
      throw new FormatError(
        file,
        `$.segmentModel.durations.${i}`,
        'maxFrames >= minFrames',
        `${dd.minFrames}..${dd.maxFrames}`,
      );
    }
  });
  const F = d.intensity.features.length;
  for (const key of ['mean', 'sd', 'weights'] as const) {
    if (d.intensity[key].length !== F) {
      throw new FormatError(
        file,
        `$.intensity.${key}`,
        `${F} entries (one per feature)`,
        `${d.intensity[key].length}`,
      );
    }
  }
  if (!d.labels.includes('sil')) throw new FormatError(file, '$.labels', 'a "sil" label');
  const analysis = checkSidecarAnalysis(d, file);
  const refused = analysis.differences.find((x) => x.refused);
  if (refused)
    throw new FormatError(
      file,
      `$.analysis.${refused.field}`,
      `${JSON.stringify(refused.current)} (this code's; the model would read features of another kind: retrain with npm run train:phones)`,
      JSON.stringify(refused.recorded),
    );
  if (analysis.message !== null) options.onWarning?.(analysis.message, analysis);
  return {
    ...d,
    format: SIDECAR_FORMAT,
    labels: d.labels as Phone[],
    segmentModel: {
      ...sm,
      logPrior: sm.logPrior.map(fromNull),
      logInitial: sm.logInitial.map(fromNull),
      logTransition: sm.logTransition.map((r) => r.map(fromNull)),
    },
  };
}

/** The model from the ONNX bytes and the sidecar (text or parsed JSON). */
export async function loadPhoneModel(
  onnxBytes: Uint8Array,
  sidecar: string | unknown,
  options: { ort?: OrtModule; sidecarName?: string; onnxName?: string } & PhoneModelLoadOptions = {},
): Promise<PhoneModel> {
  const s = parseSidecar(sidecar, options.sidecarName ?? 'phones.json', options);
  let classifier: FrameClassifier;
  try {
    classifier = await createOnnxClassifier(onnxBytes, s.inputDim, s.labels.length, { ort: options.ort });
  } catch (e) {
    throw new FormatError(
      options.onnxName ?? 'phones.onnx',
      'model bytes',
      'an ONNX model onnxruntime-web can load',
      (e as Error).message,
    );
  }
  return { sidecar: s, classifier };
}

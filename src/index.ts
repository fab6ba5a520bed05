/**
 * laughmotion: the core library. No DOM, no three.js, no Node built-ins: it runs in Node,
 * in a worker and in the page. Node-only file and corpus IO is in `laughmotion/node`;
 * the three.js character, retargeting and playback are in `laughmotion/three`.
 *
 * @module laughmotion
 */
export * from './core/streams.ts';
export * from './core/phonemes.ts';
export * from './core/types.ts';
export * from './core/errors.ts';
export { Rng } from './core/prng.ts';

// Formats (parsers take bytes or text plus a file name for error messages).
export { parseTextGrid, writeTextGrid, type TextGrid, type TextGridFormat } from './formats/textgrid.ts';
export { readLaughTextGrid, writeLaughTextGrid, laughTextGrid } from './formats/laugh-textgrid.ts';
export { readMotionCsv, writeMotionCsv, MOTION_CSV_HEADER } from './formats/motion-csv.ts';
export { parseBvh, writeBvh, type Bvh } from './formats/bvh.ts';
export { bvhToMotion, motionToBvh, DEFAULT_BVH_MAPPINGS, type BvhMapping } from './formats/bvh-motion.ts';
export { decodeWav, encodeWav, inspectWav, type WavBitDepth } from './formats/wav.ts';

// Audio analysis (Praat-exact pitch and intensity at 125 fps).
export {
  extractFeatures,
  analyseAudio,
  mixToMono,
  validateAudio,
  type FeatureOptions,
} from './analysis/features.ts';
export { praatPitch } from './analysis/praat-pitch.ts';
export { praatIntensity } from './analysis/praat-intensity.ts';
export { StreamingAnalyser } from './analysis/streaming.ts';
// The analysis settings a model records and loading checks.
export {
  currentAnalysisRecord,
  checkAnalysisRecord,
  FEATURE_VERSION,
  type AnalysisRecord,
  type AnalysisCheck,
} from './analysis/analysis-record.ts';

// Pseudo-phoneme transcription (onnxruntime-web).
export { transcribe, transcribeDetailed, transcribeToTextGrid } from './transcription/transcribe.ts';
export { loadPhoneModel, checkSidecarAnalysis, type PhoneModel } from './transcription/phone-model.ts';

// The laughter voice (source-filter rendering of a phone score).
export {
  DEFAULT_VOICE,
  renderVoice,
  withVoice,
  formantScaleOfTractLength,
  type Voice,
  type VoiceScore,
  type ScorePhone,
  type RenderedVoice,
} from './voice/index.ts';

// Models and synthesis.
export {
  parseBundle,
  validateBundle,
  serializeBundle,
  checkBundleAnalysis,
  BUNDLE_FORMAT,
  BUNDLE_VERSION,
  MODEL_TYPES,
  type Bundle,
  type ModelType,
} from './models/bundle.ts';
export {
  registerModelKind,
  unregisterModelKind,
  modelKinds,
  modelKindIds,
  type ModelKind,
  type KindSampler,
  type CheckContext,
} from './models/kinds/index.ts';
export {
  synthesize,
  synthesizeDetailed,
  type SynthesisInput,
  type SynthesisOptions,
} from './synthesis/synthesize.ts';
export { synthesizeFace, type FaceOptions } from './face/synthesize-face.ts';
export type { FaceShape, FaceTrack } from './face/face-shapes.ts';
export { laughFromAudio, type Laugh, type LaughOptions } from './laugh.ts';

// Laugh on command: the planner, the laughter voice and the whole planned laugh.
export { laugh, type PlannedLaugh, type PlannedLaughOptions } from './planned-laugh.ts';
export {
  parsePlannerModel,
  validatePlannerModel,
  serializePlannerModel,
  PLANNER_FORMAT,
  type PlannerModel,
} from './planner/planner-model.ts';
export {
  trainPlanner,
  type PlannerTrainingEpisode,
  type TrainPlannerOptions,
} from './planner/train-planner.ts';
export { planLaugh, type LaughPlan, type PlanOptions, type PlannedPhone } from './planner/plan-laugh.ts';
export type { IntensityInput, IntensityPoint } from './planner/intensity-curve.ts';
export { parseSchedule, validateSchedule, planSchedule, type ScheduledLaugh } from './planner/schedule.ts';
export {
  renderLaughAudio,
  type RenderLaughOptions,
  type RenderedLaugh,
} from './planner/render-laugh-audio.ts';
export { LAUGH_VOICES, resolveLaughVoice, type LaughVoiceEntry } from './planner/laugh-voices.ts';
export type { LhmmParams, TplhmmParams, CtplhmmParams } from './models/model-types.ts';

// Objective evaluation (paper section 4.1 and beyond).
export { evaluate, type EvaluationResult } from './evaluation/evaluate.ts';

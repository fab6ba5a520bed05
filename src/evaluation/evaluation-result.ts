/**
 * What the evaluation takes and gives (evaluate.ts): the models' access, the options with their
 * defaults, and the plain-JSON result with its Table 1, dependency, beyond-the-paper, laugh-motion,
 * discrimination and diagnostic parts.
 */
import type { GeneratorKey } from '../core/phonemes.ts';
import type { AudioFeatures, Episode, Motion } from '../core/types.ts';
import { modelKindIds } from '../models/kinds/index.ts';
import type { LhmmParams } from '../models/model-types.ts';
import type { BaselineName } from './baselines.ts';
import type { LaughSystem, LaughVerdict } from './laugh-verdict.ts';
import type { LaughMotion, MotionComparison, realCorrelations } from './motion-metrics.ts';
import type { PtRule } from './periodicity-transform.ts';
import type { TTestResult } from './stats/welch-t.ts';
import type { DependencySummary, GeneratorDependency } from './stream-dependency.ts';
import {
  DEFAULT_PT,
  DEFAULT_WINDOW,
  type Feature,
  type MeanStd,
  type PAPER_TABLE1,
  type WindowOptions,
} from './table1.ts';

/** A registered model kind's id (models/kinds/). */
export type ModelName = string;
/** The model kinds registered when this module loads (the built-in ones), in registry order. */
export const MODELS: readonly ModelName[] = modelKindIds();
export type OutputMode = 'means' | 'smooth';
export type SystemName = ModelName | BaselineName;

export interface ModelAccess {
  synthesize(
    episode: Episode,
    features: AudioFeatures,
    model: ModelName,
    seed: number,
    output: OutputMode,
  ): Motion;
  /** The LHMM of a generator's stream (for state decoding), or null when the bundle lacks it. */
  lhmm(key: GeneratorKey, stream: number): LhmmParams | null;
  /**
   * The signal the LHMMs model, from a whole-episode stream (e.g. the shake after the bundle's posture
   * split); identity when absent. States are decoded on it.
   */
  modelledSignal?(stream: Float64Array): Float64Array;
  /** The sampled state paths of a synthesis ([stream][frame]), for the diagnostics. */
  synthesizeStates?(episode: Episode, features: AudioFeatures, model: ModelName, seed: number): Int32Array[];
}

export interface EvaluationOptions {
  seeds: number[];
  models: readonly ModelName[];
  /** Output modes of synthesis; the first is the primary one (the paper's is 'means'). */
  outputs: readonly OutputMode[];
  /** PT rules; the first is the primary one (secondary output modes get only the primary rule). */
  ptRules: readonly PtRule[];
  window: WindowOptions;
  fMin: number;
  fMax: number;
  /** Circular-shift permutations for the real-data dependency test (synthetic data: at most 199). */
  permutations: number;
  dependencyMinFrames: number;
  maxLagSeconds: number;
  /** How many episodes to keep curves of for the figure. */
  figureEpisodes: number;
  /** Threshold for the per-realization "fraction with error below" (algorithms.md 4.4 step 6). */
  goodError: number;
  /**
   * Skip the Table 1 periodicity errors and the stream dependency: only the motion metrics (MotionStats
   * and the laugh-motion figures with their verdict). The real motion is still PT-analysed once with the
   * primary rule, for the oscillator baseline's frequency and amplitude.
   */
  motionOnly: boolean;
  /** The models the done-when targets apply to (every model must still beat the baselines). */
  verdictModels: readonly ModelName[];
  /** Circular shifts of each episode's vowel onsets for the pulse-sync chance rate. */
  pulseShifts: number;
  /** Seed of those shifts (the same shifts for every system). */
  pulseSeed: number;
  /**
   * Whose real motion gives the baselines their pose, frequency and amplitude (baselines.ts): the
   * training subjects' episodes (the information the models have), or, when absent, the test episodes
   * themselves (oracle statistics).
   */
  baselineFrom?: { label: string; episodes: readonly Episode[] };
  onProgress?: (message: string) => void;
}

export const DEFAULT_OPTIONS: EvaluationOptions = {
  seeds: [1, 2, 3],
  models: MODELS,
  outputs: ['means', 'smooth'],
  ptRules: ['fractional', 'integer', 'mbest'],
  window: DEFAULT_WINDOW,
  fMin: DEFAULT_PT.fMin,
  fMax: DEFAULT_PT.fMax,
  permutations: 999,
  dependencyMinFrames: 400,
  maxLagSeconds: 0.5,
  figureEpisodes: 3,
  goodError: 0.2,
  motionOnly: false,
  verdictModels: ['ctplhmm'],
  pulseShifts: 20,
  pulseSeed: 1,
};

export interface FeatureCell {
  /** Mean over seeds of the per-seed mean (std) over episodes. */
  mean: number;
  std: number;
  /** Spread of the per-seed means. */
  seedStd: number;
  seedMin: number;
  seedMax: number;
  perSeed: MeanStd[];
  /** Per-realization-and-stream errors pooled over seeds: median, IQR, and the fraction below goodError. */
  median: number;
  q1: number;
  q3: number;
  fractionGood: number;
  fractionGoodCi: [number, number];
}

export interface SystemTable {
  frequency: FeatureCell;
  amplitude: FeatureCell;
  energy: FeatureCell;
  /** Per stream, mean over episodes and seeds of [frequency, amplitude, energy] errors. */
  perStream: Record<string, number[]>;
}

export interface Table1Result {
  rule: PtRule;
  output: OutputMode;
  systems: Partial<Record<SystemName, SystemTable>>;
  /** Model comparisons on the per-episode errors (averaged over seeds): paired and Welch t. */
  comparisons: { a: SystemName; b: SystemName; feature: Feature; paired: TTestResult; welch: TTestResult }[];
  /** Mean real feature values per stream (Hz, deg, deg^2), for reading the errors. */
  realMeans: Record<string, { frequency: number; amplitude: number; energy: number }>;
}

export interface FigureEpisode {
  id: string;
  phones: { label: string; intensity: string | null; start: number; end: number }[];
  fps: number;
  /** Curves of the streams drawn in the figure. */
  streams: string[];
  real: number[][];
  synth: Partial<Record<ModelName, number[][]>>;
}

export interface EvaluationResult {
  settings: Omit<EvaluationOptions, 'onProgress' | 'baselineFrom'>;
  /** Whose statistics the still and oscillator baselines use: the training subjects, or "test subject (oracle)". */
  baselineSource: string;
  counts: {
    episodes: number;
    frames: number;
    realizations: number;
    extendedToWindow: number;
    skipped: number;
    realStreamsWithoutPeriod: number;
  };
  paper: typeof PAPER_TABLE1;
  /** Empty with motionOnly. */
  table1: Table1Result[];
  /** Null with motionOnly. */
  dependency: {
    real: { summary: DependencySummary; generators: GeneratorDependency[] };
    synthetic: Partial<Record<ModelName, DependencySummary>>;
    note: string;
  } | null;
  beyond: {
    output: OutputMode;
    systems: Partial<Record<SystemName, MotionComparison & { seedSpread: Record<string, number> }>>;
    real: ReturnType<typeof realCorrelations>;
    axisNames: readonly string[];
  }[];
  /**
   * Does the body laugh (laugh-metrics.ts)? Per output mode: the real motion's figures and each
   * system's, as ratios to real where they are magnitudes; the verdict per output mode.
   */
  laugh: {
    output: OutputMode;
    streams: string[];
    band: readonly [number, number];
    peakLagSeconds: number;
    real: LaughMotion;
    systems: Partial<Record<SystemName, LaughSystem>>;
  }[];
  verdict: LaughVerdict[];
  discrimination: {
    metric: string;
    output: OutputMode;
    models: Partial<Record<ModelName, number>>;
    baselines: Partial<Record<BaselineName, number>>;
    separates: boolean;
    note: string;
  }[];
  figures: FigureEpisode[];
  /**
   * Why the numbers look as they do: per stream, the real motion's std and the RMS of the signal the
   * LHMMs model (the shake after the bundle's posture split), the median gap between neighbouring LHMM
   * state means over the generators, and how often each model's first-seed synthesis changes state.
   */
  diagnostics: {
    streams: string[];
    realStd: number[];
    /** RMS of the signal the LHMMs model (modelledSignal), over the real test frames. */
    realShakeStd: number[];
    modelledSignal: string;
    lhmmStateGap: number[];
    /** State changes per second of each model's synthesis (first seed); empty without synthesizeStates. */
    stateChangesPerSecond: Partial<Record<ModelName, number[]>>;
  };
  timings: Record<string, number>;
}

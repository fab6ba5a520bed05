/**
 * The objective evaluation of issue 4 (paper section 4.1 and beyond), DOM-free: the CLI, the bench
 * and the demo page call `evaluate` with episodes, their audio features and a `ModelAccess`
 * (synthesis + the LHMMs for decoding), and get back one plain-JSON result.
 */
import { modelKindIds } from '../models/kinds/index.ts';
import type { GeneratorKey } from '../core/phonemes.ts';
import { Rng } from '../core/prng.ts';
import { N_STREAMS, STREAMS } from '../core/streams.ts';
import type { AudioFeatures, Episode, Motion } from '../core/types.ts';
import type { LhmmParams } from '../models/model-types.ts';
import {
  BASELINES,
  type BaselineName,
  MUST_LOSE,
  meanPose,
  oscillatorMotion,
  otherEpisodeMotion,
  stillMotion,
} from './baselines.ts';
import { PEAK_LAG_SECONDS, PULSE_BAND, vowelOnsets } from './laugh-metrics.ts';
import {
  DEFAULT_CRITERIA,
  type LaughSystem,
  type LaughVerdict,
  laughSystem,
  laughVerdict,
} from './laugh-verdict.ts';
import {
  AXIS_NAMES,
  compareMotionStats,
  type LaughMotion,
  laughMotion,
  type MotionComparison,
  MotionStats,
  realCorrelations,
} from './motion-metrics.ts';
import type { PtRule } from './periodicity-transform.ts';
import { pairedT, type TTestResult, welchT } from './stats/welch-t.ts';
import { wilsonInterval } from './stats/wilson.ts';
import {
  type DependencySegment,
  type DependencySummary,
  type GeneratorDependency,
  streamDependency,
  summarizeDependency,
} from './stream-dependency.ts';
import {
  analyseMotion,
  DEFAULT_PT,
  DEFAULT_WINDOW,
  type EpisodeErrors,
  episodeErrors,
  FEATURES,
  type Feature,
  type MeanStd,
  meanStd,
  medianIqr,
  PAPER_TABLE1,
  type RealizationFeatures,
  type RealizationSet,
  realizations,
  subjectMeans,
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
  settings: Omit<EvaluationOptions, 'onProgress'>;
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

function now(): number {
  return typeof performance !== 'undefined' ? performance.now() : Date.now();
}

function cell(perSeed: EpisodeErrors[][], feature: Feature, goodError: number): FeatureCell {
  const seedStats = perSeed.map((eps) => meanStd(eps.map((e) => e[feature])));
  const means = seedStats.map((s) => s.mean);
  const ms = meanStd(means);
  const pooled = perSeed.flatMap((eps) => eps.flatMap((e) => e.realizationErrors[feature]));
  const q = medianIqr(pooled);
  const good = pooled.filter((v) => v < goodError).length;
  return {
    mean: ms.mean,
    std: meanStd(seedStats.map((s) => s.std)).mean,
    seedStd: ms.std,
    seedMin: Math.min(...means),
    seedMax: Math.max(...means),
    perSeed: seedStats,
    median: q.median,
    q1: q.q1,
    q3: q.q3,
    fractionGood: pooled.length ? good / pooled.length : Number.NaN,
    fractionGoodCi: wilsonInterval(good, pooled.length),
  };
}

function perEpisodeMean(perSeed: EpisodeErrors[][], feature: Feature): number[] {
  const nEp = perSeed[0]?.length ?? 0;
  return Array.from({ length: nEp }, (_, i) => meanStd(perSeed.map((s) => s[i][feature])).mean);
}

/** Runs the whole evaluation. Deterministic for given inputs and options. */
export function evaluate(
  episodes: readonly Episode[],
  features: readonly AudioFeatures[],
  access: ModelAccess,
  options: Partial<EvaluationOptions> = {},
): EvaluationResult {
  const opts: EvaluationOptions = { ...DEFAULT_OPTIONS, ...options };
  const log = opts.onProgress ?? (() => {});
  const timings: Record<string, number> = {};
  if (episodes.length === 0) throw new Error('evaluate: no test episodes');
  const fps = episodes[0].motion.fps;
  const t0 = now();

  // Realizations and real features per rule.
  const sets: RealizationSet[] = episodes.map((ep) =>
    realizations(ep.phones, ep.motion.streams[0].length, ep.motion.fps, opts.window),
  );
  const pt = (rule: PtRule) => ({ rule, fMin: opts.fMin, fMax: opts.fMax, linearDetrend: true });
  const realFeat = new Map<PtRule, RealizationFeatures[][]>();
  // Motion only: the primary rule alone, for the oscillator baseline's parameters.
  for (const rule of opts.motionOnly ? opts.ptRules.slice(0, 1) : opts.ptRules) {
    realFeat.set(
      rule,
      episodes.map((ep, i) => analyseMotion(ep.motion, sets[i], pt(rule))),
    );
  }
  timings.realAnalysis = (now() - t0) / 1000;
  const primary = realFeat.get(opts.ptRules[0])!;
  let noPeriod = 0;
  for (const ep of primary)
    for (const r of ep) for (let c = 0; c < N_STREAMS; c++) if (!(r.f[c] > 0)) noPeriod++;

  // Baseline parameters from the test subject's real motion (oracle statistics, see baselines.ts).
  const pose = meanPose(episodes.map((e) => e.motion));
  const subj = subjectMeans(primary);

  // Synthesize every system once per seed and output; analyse for each rule; accumulate metrics.
  const systems: SystemName[] = [...opts.models, ...BASELINES];
  const errors = new Map<string, EpisodeErrors[][]>(); // `${rule}|${output}|${system}` -> [seed][episode]
  const stats = new Map<string, MotionStats[]>(); // `${output}|${system}` -> [seed]
  const pulseOpts = { shifts: opts.pulseShifts };
  const newStats = () => new MotionStats(fps, opts.maxLagSeconds, pulseOpts);
  // Each episode's onsets and chance-shift Rng, recreated per system so all are scored on the same shifts.
  const onsets = episodes.map((ep) => vowelOnsets(ep.phones));
  const pulse = (i: number) => ({
    onsets: onsets[i],
    rng: new Rng(opts.pulseSeed).fork(`pulse:${episodes[i].subject}/${episodes[i].id}`),
  });
  const realStats = newStats();
  for (const [i, ep] of episodes.entries()) realStats.add(ep.motion, features[i], pulse(i));
  const figureIdx = pickFigureEpisodes(episodes, opts.figureEpisodes);
  const figures: FigureEpisode[] = figureIdx.map((i) => ({
    id: `${episodes[i].subject}/${episodes[i].id}`,
    phones: episodes[i].phones.map((p) => ({
      label: p.label,
      intensity: p.intensity,
      start: p.start,
      end: p.end,
    })),
    fps,
    streams: ['torso_pitch', 'head_pitch'],
    real: ['torso_pitch', 'head_pitch'].map((s) =>
      Array.from(episodes[i].motion.streams[STREAMS.indexOf(s as never)]),
    ),
    synth: {},
  }));
  const synthMotions = new Map<string, Motion[]>(); // for the synthetic dependency test (first seed)
  const tSynth = now();
  let last = now();
  const tick = (stage: string) => {
    const t = now();
    timings[stage] = (timings[stage] ?? 0) + (t - last) / 1000;
    last = t;
  };
  for (const output of opts.outputs) {
    for (const system of systems) {
      const isBaseline = (BASELINES as readonly string[]).includes(system);
      if (isBaseline && output !== opts.outputs[0]) continue; // baselines do not depend on the output mode
      const seeds = system === 'still' || system === 'otherEpisode' ? [opts.seeds[0]] : opts.seeds;
      const seedStats: MotionStats[] = [];
      for (const seed of seeds) {
        log(`synthesize and analyse ${system} (${output}) seed ${seed}`);
        const motions = episodes.map((ep, i) => {
          const n = ep.motion.streams[0].length;
          if (system === 'still') return stillMotion(pose, n, fps);
          if (system === 'otherEpisode')
            return otherEpisodeMotion(episodes[(i + 1) % episodes.length].motion, n);
          if (system === 'oscillator') {
            return oscillatorMotion(
              pose,
              subj.f,
              subj.a,
              n,
              fps,
              new Rng(seed).fork(`oscillator:${ep.subject}/${ep.id}`),
            );
          }
          return fitLength(access.synthesize(ep, features[i], system as ModelName, seed, output), n);
        });
        if (!isBaseline && seed === opts.seeds[0] && output === opts.outputs[0]) {
          synthMotions.set(system, motions);
          for (const [k, i] of figureIdx.entries()) {
            figures[k].synth[system as ModelName] = figures[k].streams.map((s) =>
              Array.from(motions[i].streams[STREAMS.indexOf(s as never)]),
            );
          }
        }
        tick('synthesis');
        // Secondary output modes are analysed with the primary PT rule only (the rules differ in cost, not in kind).
        // The faithful mbest is the slowest rule: first seed only (reported with its seed count).
        const rules = opts.motionOnly
          ? []
          : output !== opts.outputs[0]
            ? opts.ptRules.slice(0, 1)
            : opts.ptRules.filter((r, k) => k === 0 || r !== 'mbest' || seed === seeds[0]);
        for (const rule of rules) {
          const key = `${rule}|${output}|${system}`;
          const real = realFeat.get(rule)!;
          const eps = motions.map((m, i) => episodeErrors(real[i], analyseMotion(m, sets[i], pt(rule))));
          const list = errors.get(key) ?? [];
          list.push(eps);
          errors.set(key, list);
        }
        tick('ptAnalysis');
        const st = newStats();
        for (const [i, m] of motions.entries()) st.add(m, features[i], pulse(i));
        seedStats.push(st);
        tick('motionStats');
      }
      stats.set(`${output}|${system}`, seedStats);
    }
  }
  timings.synthesisAndAnalysis = (now() - tSynth) / 1000;

  // Table 1 per rule and output.
  const table1: Table1Result[] = [];
  for (const rule of opts.motionOnly ? [] : opts.ptRules) {
    for (const output of opts.outputs) {
      if (rule !== opts.ptRules[0] && output !== opts.outputs[0]) continue;
      const res: Table1Result = { rule, output, systems: {}, comparisons: [], realMeans: {} };
      for (const system of systems) {
        const isBaseline = (BASELINES as readonly string[]).includes(system);
        const perSeed = errors.get(`${rule}|${isBaseline ? opts.outputs[0] : output}|${system}`);
        if (!perSeed) continue;
        const perStream: Record<string, number[]> = {};
        STREAMS.forEach((s, c) => {
          perStream[s] = [0, 1, 2].map(
            (k) => meanStd(perSeed.flatMap((eps) => eps.map((e) => e.perStream[c][k]))).mean,
          );
        });
        res.systems[system] = {
          frequency: cell(perSeed, 'frequency', opts.goodError),
          amplitude: cell(perSeed, 'amplitude', opts.goodError),
          energy: cell(perSeed, 'energy', opts.goodError),
          perStream,
        };
      }
      // Every later kind against every earlier one (registry order: the paper's LHMM, TPLHMM,
      // CTPLHMM), then the oscillator against the last kind.
      const kinds = modelKindIds();
      const pairs: [SystemName, SystemName][] = kinds.flatMap((a, j) =>
        kinds.slice(0, j).map((b): [SystemName, SystemName] => [a, b]),
      );
      pairs.push(['oscillator', kinds[kinds.length - 1]]);
      for (const [a, b] of pairs) {
        const ea = errors.get(
          `${rule}|${BASELINES.includes(a as BaselineName) ? opts.outputs[0] : output}|${a}`,
        );
        const eb = errors.get(`${rule}|${output}|${b}`);
        if (!ea || !eb) continue;
        for (const feature of FEATURES) {
          const xa = perEpisodeMean(ea, feature);
          const xb = perEpisodeMean(eb, feature);
          const ok = xa.map((v, i) => Number.isFinite(v) && Number.isFinite(xb[i]));
          const fa = xa.filter((_, i) => ok[i]);
          const fb = xb.filter((_, i) => ok[i]);
          if (fa.length < 3) continue;
          res.comparisons.push({ a, b, feature, paired: pairedT(fa, fb), welch: welchT(fa, fb) });
        }
      }
      const rf = realFeat.get(rule)!;
      STREAMS.forEach((s, c) => {
        const valid = rf.flatMap((ep) => ep.filter((r) => r.f[c] > 0));
        const m = (g: (r: RealizationFeatures) => number) => meanStd(valid.map(g)).mean;
        res.realMeans[s] = {
          frequency: m((r) => r.f[c]),
          amplitude: m((r) => r.a[c]),
          energy: m((r) => r.e[c]),
        };
      });
      table1.push(res);
    }
  }

  // Stream dependency: the bundle's LHMMs decode the real test-subject motion, then each model's.
  const tDep = now();
  const modelled = (x: Float64Array) => (access.modelledSignal ? access.modelledSignal(x) : x);
  const depSegments = (motions: readonly Motion[]): DependencySegment[] =>
    motions.flatMap((m, i) => {
      const sig = m.streams.map(modelled);
      return sets[i].list.map((r) => ({ key: r.key, streams: sig.map((s) => s.subarray(r.start, r.end)) }));
    });
  const depOpts = { permutations: opts.permutations, minLag: fps, minFrames: opts.dependencyMinFrames };
  let realGens: GeneratorDependency[] = [];
  if (!opts.motionOnly) {
    log(`stream dependency of the real motion (${opts.permutations} circular shifts per pair)`);
    realGens = streamDependency(
      depSegments(episodes.map((e) => e.motion)),
      (k, c) => access.lhmm(k, c),
      new Rng(opts.seeds[0]).fork('dependency:real'),
      depOpts,
    );
  }
  const synthDep: Partial<Record<ModelName, DependencySummary>> = {};
  const synthPerms = Math.min(opts.permutations, 199);
  for (const model of opts.motionOnly ? [] : opts.models) {
    const motions = synthMotions.get(model);
    if (!motions) continue;
    log(`stream dependency of ${model} output`);
    const gens = streamDependency(
      depSegments(motions),
      (k, c) => access.lhmm(k, c),
      new Rng(opts.seeds[0]).fork(`dependency:${model}`),
      { ...depOpts, permutations: synthPerms },
    );
    synthDep[model] = summarizeDependency(gens, synthPerms);
  }
  timings.dependency = (now() - tDep) / 1000;

  // Beyond the paper.
  const realCorr = realCorrelations(realStats);
  const beyond: EvaluationResult['beyond'] = [];
  for (const output of opts.outputs) {
    const entry: EvaluationResult['beyond'][number] = {
      output,
      systems: {},
      real: realCorr,
      axisNames: AXIS_NAMES,
    };
    for (const system of systems) {
      const isBaseline = (BASELINES as readonly string[]).includes(system);
      const seedStats = stats.get(`${isBaseline ? opts.outputs[0] : output}|${system}`);
      if (!seedStats) continue;
      const comps = seedStats.map((s) => compareMotionStats(realStats, s));
      const scalar = (c: MotionComparison): Record<string, number> => ({
        lsdMean: c.lsdMean,
        w1VelocityRelMean: c.w1VelocityRelMean,
        w1AccelerationRelMean: c.w1AccelerationRelMean,
        energyTorsoRms: c.energyTorso.rmsToReal,
        headTorsoRmsMean: c.headTorsoRmsMean,
      });
      const scalars = comps.map(scalar);
      const avg = averageComparisons(comps);
      const seedSpread: Record<string, number> = {};
      for (const k of Object.keys(scalars[0])) seedSpread[k] = meanStd(scalars.map((s) => s[k])).std;
      entry.systems[system] = { ...avg, seedSpread };
    }
    beyond.push(entry);
  }

  // Does the body laugh? The laugh-motion figures per output mode and the done-when verdict.
  const realLaugh = laughMotion(realStats, PEAK_LAG_SECONDS);
  const laugh: EvaluationResult['laugh'] = [];
  const verdict: LaughVerdict[] = [];
  for (const output of opts.outputs) {
    const sysLaugh: Partial<Record<SystemName, LaughSystem>> = {};
    for (const system of systems) {
      const isBaseline = (BASELINES as readonly string[]).includes(system);
      const seedStats = stats.get(`${isBaseline ? opts.outputs[0] : output}|${system}`);
      if (!seedStats) continue;
      sysLaugh[system] = laughSystem(
        realLaugh,
        seedStats.map((s) => laughMotion(s, PEAK_LAG_SECONDS)),
      );
    }
    laugh.push({
      output,
      streams: [...STREAMS],
      band: PULSE_BAND,
      peakLagSeconds: PEAK_LAG_SECONDS,
      real: realLaugh,
      systems: sysLaugh,
    });
    verdict.push(laughVerdict(output, realLaugh, sysLaugh, opts.verdictModels, DEFAULT_CRITERIA));
  }

  // Which metrics rank both baselines below every model?
  const discrimination: EvaluationResult['discrimination'] = [];
  const judge = (metric: string, output: OutputMode, value: (s: SystemName) => number | undefined) => {
    const models: Partial<Record<ModelName, number>> = {};
    const baselines: Partial<Record<BaselineName, number>> = {};
    for (const m of opts.models) {
      const v = value(m);
      if (v !== undefined) models[m] = v;
    }
    for (const b of BASELINES) {
      const v = value(b);
      if (v !== undefined) baselines[b] = v;
    }
    const worstModel = Math.max(...(Object.values(models) as number[]).filter(Number.isFinite));
    const beaten = MUST_LOSE.filter((b) => !((baselines[b] ?? Number.POSITIVE_INFINITY) > worstModel));
    discrimination.push({
      metric,
      output,
      models,
      baselines,
      separates: beaten.length === 0,
      note:
        beaten.length === 0
          ? 'both baselines score worse than every model'
          : `cannot tell ${beaten.join(' and ')} from the models (scores no worse than the worst model)`,
    });
  };
  for (const output of opts.outputs) {
    const t = table1.find((x) => x.rule === opts.ptRules[0] && x.output === output);
    if (t)
      for (const f of FEATURES)
        judge(`table1.${opts.ptRules[0]}.${f}`, output, (s) => t.systems[s]?.[f].mean);
    const b = beyond.find((x) => x.output === output)!;
    judge('lsdMean', output, (s) => b.systems[s]?.lsdMean);
    judge('w1VelocityRelMean', output, (s) => b.systems[s]?.w1VelocityRelMean);
    judge('w1AccelerationRelMean', output, (s) => b.systems[s]?.w1AccelerationRelMean);
    judge('energyTorsoRms', output, (s) => b.systems[s]?.energyTorso.rmsToReal);
    judge('headTorsoRmsMean', output, (s) => b.systems[s]?.headTorsoRmsMean);
  }
  const diagnostics = computeDiagnostics(episodes, features, sets, access, opts);
  timings.total = (now() - t0) / 1000;

  const { onProgress: _drop, ...settings } = opts;
  return {
    settings,
    counts: {
      episodes: episodes.length,
      frames: episodes.reduce((a, e) => a + e.motion.streams[0].length, 0),
      realizations: sets.reduce((a, s) => a + s.list.length, 0),
      extendedToWindow: sets.reduce((a, s) => a + s.extended, 0),
      skipped: sets.reduce((a, s) => a + s.skipped, 0),
      realStreamsWithoutPeriod: noPeriod,
    },
    paper: PAPER_TABLE1,
    table1,
    dependency: opts.motionOnly
      ? null
      : {
          real: { summary: summarizeDependency(realGens, opts.permutations), generators: realGens },
          synthetic: synthDep,
          note:
            "States decoded by Viterbi with the bundle's LHMM of each generator and stream, on the signal the " +
            `LHMMs model (${access.modelledSignal ? 'the shake after the posture split' : 'the raw angles'}), ` +
            "each phone realization's own frames, pooled per generator. Real = the test subject's motion; synthetic = " +
            `each model's output (first seed, ${opts.outputs[0]}), permutation test with ${synthPerms} shifts.`,
        },
    beyond,
    laugh,
    verdict,
    discrimination,
    figures,
    diagnostics,
    timings,
  };
}

/** Synthesis may round the last frame differently: pad with the last value or cut to n frames. */
function fitLength(m: Motion, n: number): Motion {
  return {
    fps: m.fps,
    streams: m.streams.map((s) => {
      if (s.length === n) return s;
      const out = new Float64Array(n);
      out.set(s.subarray(0, Math.min(n, s.length)));
      for (let i = s.length; i < n; i++) out[i] = s.length ? s[s.length - 1] : 0;
      return out;
    }),
  };
}

/** Up to k episodes of 4-12 s (else the longest ones), spread over the list. */
function pickFigureEpisodes(episodes: readonly Episode[], k: number): number[] {
  const dur = episodes.map((e) => e.motion.streams[0].length / e.motion.fps);
  let idx = dur.flatMap((d, i) => (d >= 4 && d <= 12 ? [i] : []));
  if (idx.length < k)
    idx = dur
      .map((_, i) => i)
      .sort((a, b) => dur[b] - dur[a])
      .slice(0, k)
      .sort((a, b) => a - b);
  if (idx.length <= k) return idx;
  return Array.from({ length: k }, (_, j) => idx[Math.floor(((j + 0.5) * idx.length) / k)]);
}

function averageComparisons(list: MotionComparison[]): MotionComparison {
  if (list.length === 1) return list[0];
  const avgArr = (f: (c: MotionComparison) => number[]) =>
    f(list[0]).map((_, i) => list.reduce((a, c) => a + f(c)[i], 0) / list.length);
  const avg = (f: (c: MotionComparison) => number) => list.reduce((a, c) => a + f(c), 0) / list.length;
  const corr = (f: (c: MotionComparison) => MotionComparison['energyTorso']) => ({
    curve: avgArr((c) => f(c).curve),
    peakLagSeconds: avg((c) => f(c).peakLagSeconds),
    peakR: avg((c) => f(c).peakR),
    rmsToReal: avg((c) => f(c).rmsToReal),
  });
  return {
    lsd: avgArr((c) => c.lsd),
    lsdMean: avg((c) => c.lsdMean),
    w1Velocity: avgArr((c) => c.w1Velocity),
    w1VelocityRel: avgArr((c) => c.w1VelocityRel),
    w1VelocityRelMean: avg((c) => c.w1VelocityRelMean),
    w1Acceleration: avgArr((c) => c.w1Acceleration),
    w1AccelerationRel: avgArr((c) => c.w1AccelerationRel),
    w1AccelerationRelMean: avg((c) => c.w1AccelerationRelMean),
    energyTorso: corr((c) => c.energyTorso),
    headTorso: list[0].headTorso.map((_, k) => corr((c) => c.headTorso[k])),
    headTorsoRmsMean: avg((c) => c.headTorsoRmsMean),
  };
}

function computeDiagnostics(
  episodes: readonly Episode[],
  features: readonly AudioFeatures[],
  sets: readonly RealizationSet[],
  access: ModelAccess,
  opts: EvaluationOptions,
): EvaluationResult['diagnostics'] {
  const realStd: number[] = [];
  const realShakeStd: number[] = [];
  for (let c = 0; c < N_STREAMS; c++) {
    let n = 0;
    let s = 0;
    let s2 = 0;
    let m2 = 0;
    for (const ep of episodes) {
      const x = ep.motion.streams[c];
      const y = access.modelledSignal ? access.modelledSignal(x) : x;
      for (let t = 0; t < x.length; t++) {
        s += x[t];
        s2 += x[t] * x[t];
        m2 += y[t] * y[t];
        n++;
      }
    }
    realStd.push(n > 1 ? Math.sqrt(Math.max(0, s2 / n - (s / n) ** 2)) : Number.NaN);
    realShakeStd.push(n > 0 ? Math.sqrt(m2 / n) : Number.NaN);
  }
  const keys = [...new Set(sets.flatMap((st) => st.list.map((r) => r.key)))];
  const lhmmStateGap = Array.from({ length: N_STREAMS }, (_, c) => {
    const gaps: number[] = [];
    for (const k of keys) {
      const m = access.lhmm(k, c);
      if (!m) continue;
      const u = [...new Set(m.means)].sort((a, b) => a - b);
      const g = u.slice(1).map((v, i) => v - u[i]);
      if (g.length) gaps.push(medianIqr(g).median);
    }
    return medianIqr(gaps).median;
  });
  const stateChangesPerSecond: Partial<Record<ModelName, number[]>> = {};
  if (access.synthesizeStates) {
    for (const model of opts.models) {
      const ch = new Array<number>(N_STREAMS).fill(0);
      let frames = 0;
      for (const [i, ep] of episodes.entries()) {
        const st = access.synthesizeStates(ep, features[i], model, opts.seeds[0]);
        for (let c = 0; c < N_STREAMS; c++)
          for (let t = 1; t < st[c].length; t++) if (st[c][t] !== st[c][t - 1]) ch[c]++;
        frames += st[0].length;
      }
      const fps = episodes[0]?.motion.fps ?? 125;
      stateChangesPerSecond[model] = ch.map((v) => (frames ? v / (frames / fps) : Number.NaN));
    }
  }
  return {
    streams: [...STREAMS],
    realStd,
    realShakeStd,
    modelledSignal: access.modelledSignal ? 'the bundle posture split (shake)' : 'the raw angles',
    lhmmStateGap,
    stateChangesPerSecond,
  };
}

/**
 * Training of a 'carried' bundle (bundle.ts chainState): the 23 generators of each stream share one loop
 * chain and are trained together over whole episodes (switching-chains.ts), then coupled
 * (coupled/switching-coupling.ts). Every generator entry stores the shared chain with its own transitions,
 * so the bundle has the same per-generator layout as the paper's 'restart' bundles.
 */
import { GENERATOR_KEYS, type GeneratorKey } from '../core/phonemes.ts';
import { FPS, N_STREAMS, STREAMS } from '../core/streams.ts';
import { LaggedCorrelation } from '../evaluation/cross-correlation.ts';
import type { AudioFeatures, Episode } from '../core/types.ts';
import { type Bundle, bundlePostureSplit, type GeneratorEntry } from './bundle.ts';
import {
  CONTEXT_DIM,
  contextFeatures,
  delayContext,
  type FeatureNormalization,
  fitNormalization,
} from './context-features.ts';
import {
  type CouplingExamples,
  type CouplingMStepInput,
  type CouplingMStepResult,
  CouplingShard,
  type CouplingSweeps,
  mStepU,
  type SwitchingCoupledSequence,
  type SwitchingCouplingOptions,
  switchingCouplingSteps,
  trainSwitchingCoupling,
} from './coupled/switching-coupling.ts';
import { templateByName } from './emission-templates.ts';
import { POSTURE_WINDOW, type PostureSplit, splitPosture } from './posture.ts';
import {
  chooseSwitchingLhmm,
  lhmmOfGroup,
  type SwitchingLhmm,
  type SwitchingSequence,
  type SwitchingTplhmm,
  switchingLogLik,
  trainSwitchingTplhmm,
  tplhmmOfGroup,
} from './switching-chains.ts';
import { assembleBundle, type ProvenanceInput } from './train-bundle.ts';
import { generatorRuns } from './training-data.ts';
import type { TplhmmParams } from './model-types.ts';

export interface CarriedOptions {
  seed: number;
  quick?: boolean;
  skipCoupled?: boolean;
  /** TPLHMM slope ridge (switching-chains.ts). */
  lambdaSlope?: number;
  /**
   * Read the phone sequence as late as the audio context (features.phoneLagFrames = the response lag):
   * the generator of frame t is that of the phone at t - lag. Default DEFAULT_PHONE_LAG.
   */
  phoneLag?: boolean;
  /**
   * Names of the emission templates tried for the shake chains (emission-templates.ts templateByName),
   * the one with the best training likelihood kept per stream. Default SHAKE_TEMPLATES.
   */
  shakeTemplates?: readonly string[];
  /** The same for the sway chains (default SWAY_TEMPLATES; e.g. a ladder, emission-templates.ts). */
  swayTemplates?: readonly string[];
  /**
   * The posture / shake split: a zero-phase Butterworth low-pass at this cutoff (Hz), or 0 (the default)
   * for the posture window's moving averages (posture.ts; models/README.md, "Why the shake chains park").
   */
  postureLowPassHz?: number;
  onProgress?: (stage: string, done: number, total: number) => void;
}

/** An episode on the motion grid: each frame's generator, each stream's shake and posture, phi. */
export interface CarriedEpisode {
  T: number;
  group: Int32Array;
  shake: Float64Array[];
  posture: Float64Array[];
  /** posture minus the episode's rest posture: what the sway chains model. */
  sway: Float64Array[];
  phi: Float64Array;
}

const SIL = GENERATOR_KEYS.indexOf('sil');

export const DEFAULT_PHONE_LAG = true;

/** The split a carried training uses for these options. */
function postureSplitOf(options: CarriedOptions): PostureSplit {
  const hz = options.postureLowPassHz ?? 0;
  return hz > 0 ? { window: POSTURE_WINDOW, lowPassHz: hz, fps: FPS } : { window: POSTURE_WINDOW };
}

/** The generator sequence read `lag` frames late (silence before): the body answers a phone after a delay. */
export function delayGroup(group: Int32Array, lag: number): Int32Array {
  if (lag <= 0) return group;
  const out = new Int32Array(group.length).fill(SIL);
  out.set(group.subarray(0, Math.max(0, group.length - lag)), lag);
  return out;
}

export function carriedEpisode(
  ep: Episode,
  f: AudioFeatures,
  norm: FeatureNormalization,
  split: PostureSplit | number = POSTURE_WINDOW,
  lagFrames = 0,
): CarriedEpisode {
  const T = ep.motion.streams[0]?.length ?? 0;
  const group = new Int32Array(T).fill(SIL);
  for (const r of generatorRuns(ep.phones, ep.motion.fps, T))
    group.fill(GENERATOR_KEYS.indexOf(r.key), r.a, r.b);
  const parts = ep.motion.streams.slice(0, N_STREAMS).map((y) => splitPosture(y, split));
  return {
    T,
    group,
    shake: parts.map((s) => s.shake),
    posture: parts.map((s) => s.posture),
    sway: parts.map((s) => {
      // Relative to the episode's own rest (its mean posture over silence frames, else over all frames), so
      // a laugh that leans back throughout keeps its lean while each episode's resting offset is removed.
      let m = 0;
      let n = 0;
      for (let t = 0; t < T; t++)
        if (group[t] === SIL) {
          m += s.posture[t];
          n++;
        }
      if (n === 0) for (let t = 0; t < T; t++) m += s.posture[t];
      m /= Math.max(n || T, 1);
      return s.posture.map((v) => v - m);
    }),
    phi: delayContext(contextFeatures(f, norm, 0, T), lagFrames),
  };
}

const TORSO_PITCH = STREAMS.indexOf('torso_pitch');

/**
 * The delay (frames, 0 to 0.3 s) from the audio to the body's answer in the training data: the lag of the
 * largest |r| between the energy feature and the torso-pitch shake velocity, pooled over episodes.
 */
export function responseLag(eps: readonly CarriedEpisode[], maxLag = Math.round(0.3 * FPS)): number {
  const corr = new LaggedCorrelation(maxLag);
  for (const e of eps) {
    const energy = Float64Array.from({ length: e.T }, (_, t) => e.phi[t * CONTEXT_DIM + 2]);
    const y = e.shake[TORSO_PITCH];
    const v = Float64Array.from({ length: e.T }, (_, t) => (t > 0 && t < e.T - 1 ? y[t + 1] - y[t - 1] : 0));
    corr.add(energy, v);
  }
  const r = corr.result();
  let best = 0;
  for (let lag = 1; lag <= maxLag; lag++)
    if (Math.abs(r[maxLag + lag]) > Math.abs(r[maxLag + best])) best = lag;
  return best;
}

/** Mean posture per generator and stream (degrees); a generator without frames gets silence's. */
function generatorPostures(eps: readonly CarriedEpisode[]): {
  posture: number[][];
  frames: number[];
  segments: number[];
} {
  const G = GENERATOR_KEYS.length;
  const sum = Array.from({ length: G }, () => new Float64Array(N_STREAMS));
  const frames = new Array<number>(G).fill(0);
  const segments = new Array<number>(G).fill(0);
  for (const e of eps)
    for (let t = 0; t < e.T; t++) {
      const g = e.group[t];
      if (t === 0 || e.group[t - 1] !== g) segments[g]++;
      frames[g]++;
      for (let c = 0; c < N_STREAMS; c++) sum[g][c] += e.posture[c][t];
    }
  const posture = sum.map((s, g) =>
    Array.from(s, (v, c) => (frames[g] > 0 ? v / frames[g] : sum[SIL][c] / Math.max(frames[SIL], 1))),
  );
  return { posture, frames, segments };
}

export interface CarriedFit {
  bundle: Bundle;
  /** Whole-episode training log-likelihood per model (6 streams). */
  logLik: { lhmm: number; tplhmm: number; frames: number };
  streams: { lhmm: SwitchingLhmm; tplhmm: SwitchingTplhmm }[];
  sway: { lhmm: SwitchingLhmm; tplhmm: SwitchingTplhmm }[];
}

/** Loop templates tried for the shake and the sway chains (emission-templates.ts). */
export const SHAKE_TEMPLATES = ['sine8x5', 'sine8x7', 'sine12x7'] as const;
export const SWAY_TEMPLATES = ['sine8x5', 'sine12x7'] as const;
const templates = (names: readonly string[]) => names.map((n) => templateByName(n)!);

/** One stream's shake or sway chains: LHMM (template chosen on training LL) then TPLHMM. */
export interface CarriedBandTask {
  c: number;
  band: 'shake' | 'sway';
  seqs: SwitchingSequence[];
  quick: boolean;
  lambdaSlope?: number;
  /** Template names tried (default SHAKE_TEMPLATES or SWAY_TEMPLATES by band). */
  templates?: readonly string[];
}

export interface CarriedBandFit {
  lhmm: SwitchingLhmm;
  tplhmm: SwitchingTplhmm;
}

/** A pure function of its task, so it runs in any thread (node/train-worker.ts). */
export function fitCarriedBand(task: CarriedBandTask): CarriedBandFit {
  const G = GENERATOR_KEYS.length;
  const names = task.templates ?? (task.band === 'shake' ? SHAKE_TEMPLATES : SWAY_TEMPLATES);
  const lhmm = chooseSwitchingLhmm(task.seqs, G, task.quick ? { maxIter: 8 } : {}, templates(names));
  const tplhmm = trainSwitchingTplhmm(lhmm, task.seqs, CONTEXT_DIM, {
    lambdaSlope: task.lambdaSlope,
    maxIter: task.quick ? 4 : 12,
  });
  return { lhmm, tplhmm };
}

/** The coupling's E-step over all training sequences, opened on an executor (its threads hold the paths). */
export interface CouplingEStepper {
  /** Examples per chain, in sequence order (switching-coupling.ts CouplingShard.estep). */
  run(it: number, U: (Float64Array | null)[][], sweeps: CouplingSweeps): Promise<CouplingExamples[]>;
  close(): Promise<void>;
}

/**
 * Where the units of carried training run. Every unit is a pure function of its input (the coupling's
 * E-step of each sequence depends on its own index and path only), so the bundle is the same whichever
 * executor runs them, however it splits the sequences, and in whatever order the units finish.
 */
export interface CarriedExecutor {
  band(task: CarriedBandTask): Promise<CarriedBandFit>;
  couplingEStep(
    chainsByGroup: TplhmmParams[][],
    seqs: SwitchingCoupledSequence[],
    seed: number,
  ): Promise<CouplingEStepper>;
  /** The coupling's per-chain M-steps of one MCEM iteration; results in chain order. */
  couplingMSteps(inputs: CouplingMStepInput[]): Promise<CouplingMStepResult[]>;
}

/** Everything in this thread. */
export const serialExecutor: CarriedExecutor = {
  band: async (task) => fitCarriedBand(task),
  async couplingEStep(chainsByGroup, seqs, seed) {
    const shard = new CouplingShard(chainsByGroup, seqs, 0, seed);
    return { run: async (it, U, sweeps) => shard.estep(it, U, sweeps), close: async () => shard.close() };
  },
  couplingMSteps: async (inputs) => inputs.map(mStepU),
};

interface CarriedPrepared {
  t0: number;
  norm: FeatureNormalization;
  lagFrames: number;
  phoneLagFrames: number;
  eps: CarriedEpisode[];
  bandTasks: CarriedBandTask[];
  split: PostureSplit;
}

function prepareCarried(
  episodes: readonly Episode[],
  features: readonly AudioFeatures[],
  options: CarriedOptions,
): CarriedPrepared {
  const t0 = performance.now();
  const norm = fitNormalization(features);
  const split = postureSplitOf(options);
  const undelayed = episodes.map((ep, i) => carriedEpisode(ep, features[i], norm, split));
  const lagFrames = responseLag(undelayed);
  const phoneLagFrames = (options.phoneLag ?? DEFAULT_PHONE_LAG) ? lagFrames : 0;
  const eps = undelayed.map((e) => ({
    ...e,
    phi: delayContext(e.phi, lagFrames),
    group: delayGroup(e.group, phoneLagFrames),
  }));
  const bandTasks: CarriedBandTask[] = [];
  for (const band of ['shake', 'sway'] as const)
    for (let c = 0; c < N_STREAMS; c++)
      bandTasks.push({
        c,
        band,
        seqs: eps.map((e) => ({ y: e[band][c], group: e.group, phi: e.phi })),
        quick: options.quick ?? false,
        lambdaSlope: options.lambdaSlope,
        templates: band === 'shake' ? options.shakeTemplates : options.swayTemplates,
      });
  return { t0, norm, lagFrames, phoneLagFrames, eps, bandTasks, split };
}

const progressTotal = (options: CarriedOptions) => N_STREAMS * 2 + (options.skipCoupled ? 0 : 1);

function couplingArgs(
  p: CarriedPrepared,
  streams: readonly CarriedBandFit[],
  options: CarriedOptions,
): [TplhmmParams[][], SwitchingCoupledSequence[], SwitchingCouplingOptions] {
  const chainsByGroup: TplhmmParams[][] = GENERATOR_KEYS.map((_, g) =>
    streams.map((s) => tplhmmOfGroup(s.lhmm, s.tplhmm, g)),
  );
  return [
    chainsByGroup,
    p.eps.map((e) => ({ obs: e.shake, group: e.group, phi: e.phi })),
    { seed: options.seed, iterations: options.quick ? 2 : 8 },
  ];
}

function assembleCarried(
  p: CarriedPrepared,
  fits: readonly CarriedBandFit[],
  U: number[][][][] | null,
  options: CarriedOptions,
  prov: ProvenanceInput,
): CarriedFit {
  const { eps, norm, lagFrames, phoneLagFrames } = p;
  const quick = options.quick ?? false;
  const notes: string[] = [
    `context delay ${lagFrames} frames (${((1000 * lagFrames) / FPS).toFixed(0)} ms): the training energy -> torso-pitch velocity lag`,
    `phone delay ${phoneLagFrames} frames`,
    ...fits.map(
      (f, u) =>
        `stream ${p.bandTasks[u].c} ${p.bandTasks[u].band}: template ${f.lhmm.template}, LL lhmm ${f.lhmm.logLik.toFixed(1)}, tplhmm ${f.tplhmm.logLik.toFixed(1)}`,
    ),
  ];
  const streams = fits.slice(0, N_STREAMS);
  const sway = fits.slice(N_STREAMS);
  const chainsByGroup: TplhmmParams[][] = GENERATOR_KEYS.map((_, g) =>
    streams.map((s) => tplhmmOfGroup(s.lhmm, s.tplhmm, g)),
  );
  const { posture, frames, segments } = generatorPostures(eps);
  const generators: Record<GeneratorKey, GeneratorEntry> = {};
  for (const [g, key] of GENERATOR_KEYS.entries())
    generators[key] = {
      data: { segments: segments[g], frames: frames[g] },
      fallback: null,
      posture: posture[g],
      lhmm: {
        chains: streams.map((s) => lhmmOfGroup(s.lhmm, g)),
        templates: streams.map((s) => s.lhmm.template),
      },
      tplhmm: { chains: chainsByGroup[g] },
      ctplhmm: U ? { chains: chainsByGroup[g], U } : null,
      sway: {
        lhmm: { chains: sway.map((s) => lhmmOfGroup(s.lhmm, g)) },
        tplhmm: { chains: sway.map((s) => tplhmmOfGroup(s.lhmm, s.tplhmm, g)) },
      },
      logLik: null,
    };
  const nFrames = eps.reduce((a, e) => a + e.T, 0);
  const logLik = {
    lhmm: streams.reduce((a, s) => a + s.lhmm.logLik, 0),
    tplhmm: streams.reduce((a, s) => a + s.tplhmm.logLik, 0),
    frames: nFrames,
  };
  const seconds = (performance.now() - p.t0) / 1000;
  const bundle = assembleBundle(
    norm,
    generators,
    { seed: options.seed, quick },
    { ...prov, notes: [...(prov.notes ?? []), ...notes] },
    seconds,
    POSTURE_WINDOW,
    'carried',
  );
  bundle.provenance.finalLogLik = { episodes: { ...logLik, ctplhmm: null } };
  bundle.features.lagFrames = lagFrames;
  if (phoneLagFrames > 0) bundle.features.phoneLagFrames = phoneLagFrames;
  if (p.split.lowPassHz !== undefined) bundle.postureSplit = { lowPassHz: p.split.lowPassHz };
  return { bundle, logLik, streams, sway };
}

/** Carried training in this thread (tests, small corpora); the same bundle as trainCarriedBundleWith. */
export function trainCarriedBundle(
  episodes: readonly Episode[],
  features: readonly AudioFeatures[],
  options: CarriedOptions,
  prov: ProvenanceInput,
): CarriedFit {
  const p = prepareCarried(episodes, features, options);
  const total = progressTotal(options);
  let done = 0;
  const fits = p.bandTasks.map((task) => {
    const fit = fitCarriedBand(task);
    options.onProgress?.(`stream ${task.c} ${task.band}`, ++done, total);
    return fit;
  });
  let U: number[][][][] | null = null;
  if (!options.skipCoupled) {
    U = trainSwitchingCoupling(...couplingArgs(p, fits.slice(0, N_STREAMS), options)).U;
    options.onProgress?.('coupling', ++done, total);
  }
  return assembleCarried(p, fits, U, options, prov);
}

/**
 * Carried training with its units on an executor (node/carried-executor.ts: worker threads): the 12
 * band fits are independent; the coupling starts once the 6 shake fits are done (the sway fits go on
 * beside it), its E-step split over the threads by sequences, its per-chain M-steps spread over them.
 */
export async function trainCarriedBundleWith(
  episodes: readonly Episode[],
  features: readonly AudioFeatures[],
  options: CarriedOptions,
  prov: ProvenanceInput,
  exec: CarriedExecutor,
): Promise<CarriedFit> {
  const p = prepareCarried(episodes, features, options);
  const total = progressTotal(options);
  let done = 0;
  const running = p.bandTasks.map((task) =>
    exec.band(task).then((fit) => {
      options.onProgress?.(`stream ${task.c} ${task.band}`, ++done, total);
      return fit;
    }),
  );
  // The coupling needs the shake chains only (queued first); the sway fits run beside it.
  const shake = await Promise.all(running.slice(0, N_STREAMS));
  let U: number[][][][] | null = null;
  if (!options.skipCoupled) {
    const [chainsByGroup, seqs, copts] = couplingArgs(p, shake, options);
    const estep = await exec.couplingEStep(chainsByGroup, seqs, copts.seed ?? 1);
    try {
      const steps = switchingCouplingSteps(chainsByGroup, copts);
      for (let r = steps.next(); ; ) {
        if (r.done) {
          U = r.value.U;
          break;
        }
        const q = r.value;
        r = steps.next(
          q.kind === 'estep' ? await estep.run(q.it, q.U, q.sweeps) : await exec.couplingMSteps(q.inputs),
        );
      }
    } finally {
      await estep.close();
    }
    options.onProgress?.('coupling', ++done, total);
  }
  const fits = await Promise.all(running);
  return assembleCarried(p, fits, U, options, prov);
}

/** Exact whole-episode log-likelihood of held-out episodes under a carried bundle's LHMM and TPLHMM. */
export function carriedLogLik(
  bundle: Bundle,
  episodes: readonly Episode[],
  features: readonly AudioFeatures[],
): { lhmm: number; tplhmm: number; frames: number } {
  const norm = bundle.features.normalization;
  const eps = episodes.map((ep, i) => {
    const e = carriedEpisode(
      ep,
      features[i],
      norm,
      bundlePostureSplit(bundle),
      bundle.features.lagFrames ?? 0,
    );
    return { ...e, group: delayGroup(e.group, bundle.features.phoneLagFrames ?? 0) };
  });
  const out = { lhmm: 0, tplhmm: 0, frames: eps.reduce((a, e) => a + e.T, 0) };
  for (let c = 0; c < N_STREAMS; c++) {
    const seqs = eps.map((e) => ({ y: e.shake[c], group: e.group, phi: e.phi }));
    const lh = GENERATOR_KEYS.map((k) => bundle.generators[k].lhmm!.chains[c]);
    const tp = GENERATOR_KEYS.map((k) => bundle.generators[k].tplhmm!.chains[c]);
    out.lhmm += switchingLogLik(lh, null, seqs);
    out.tplhmm += switchingLogLik(lh, tp, seqs);
  }
  return out;
}

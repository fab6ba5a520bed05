/**
 * Training of the 23 Animation Generators (paper section 3): for each (phoneme, intensity) key, per stream
 * an LHMM (template choice + Baum-Welch), a TPLHMM (GEM from that LHMM), then the 6 TPLHMMs coupled into a
 * CTPLHMM by the coupled helper's MCEM (coupled-tplhmm.ts). Generators with too little data fall back to
 * the same phoneme at the other intensity, then to silence; the bundle records it.
 */
import { GENERATOR_KEYS, type GeneratorKey } from '../core/phonemes.ts';
import { Rng } from '../core/prng.ts';
import { N_STREAMS } from '../core/streams.ts';
import type { GeneratorEntry, ModelLogLik } from './bundle.ts';
import { CONTEXT_DIM } from './context-features.ts';
import {
  type CoupledSequence,
  compileCoupledModel,
  coupledLogLikelihoodAnnealed,
  initCoupled,
  trainCoupled,
} from './coupled-tplhmm.ts';
import { DEFAULT_TEMPLATES, type EmissionTemplate, templateByName } from './emission-templates.ts';
import { fitStreamLhmm, lhmmLogLik } from './loop-hmm.ts';
import type { CtplhmmParams, LhmmParams, TplhmmParams } from './model-types.ts';
import { tplhmmFromLhmm, tplhmmLogLik, trainTplhmm } from './tp-loop-hmm.ts';
import { phiRows, type TrainingSegment } from './training-data.ts';
import { chooseDurationStrength, chooseRidge, shakeCycleFrames, validationFolds } from './validation.ts';

export interface LogEvent {
  key: GeneratorKey;
  model: 'lhmm' | 'tplhmm' | 'ctplhmm';
  /** Stream index for the per-stream models; null for the coupled model. */
  stream: number | null;
  template?: string;
  iteration: number;
  /** Log-likelihood (ctplhmm: mean complete-data log-likelihood of the kept Gibbs samples). */
  logLik: number;
}

export interface TrainOptions {
  seed: number;
  quick?: boolean;
  /** A generator needs at least this many segments and frames of its own (defaults 3 and 250 = 2 s). */
  minSegments?: number;
  minFrames?: number;
  /** Candidate duration-prior strengths and slope ridges for validation (defaults below; quick: 2 each). */
  durationStrengths?: readonly number[];
  slopeRidges?: readonly number[];
  /** Skip the coupled model (CTPLHMM slot left null). */
  skipCoupled?: boolean;
  /** Annealing levels of the coupled model's AIS likelihood on the training data (0 = skip; default 0). */
  aisLevels?: number;
  onLog?: (e: LogEvent) => void;
}

export function templatesFor(quick: boolean): readonly EmissionTemplate[] {
  return quick
    ? DEFAULT_TEMPLATES.filter((t) => t.name === 'mhml4' || t.name === 'sine8x5')
    : DEFAULT_TEMPLATES;
}

/** What validation chose for one generator, per stream (for the bundle's provenance notes). */
export interface TrainingChoices {
  /** 'subjects' (leave one subject out), 'episodes' (odd/even) or 'none' (too little data: defaults). */
  folds: 'subjects' | 'episodes' | 'none';
  /** Frames per shake cycle measured on the training frames (null: no crossing, no prior). */
  cycleFrames: (number | null)[];
  /** Chosen duration-prior strength (pseudo-transitions per state; 0 = plain ML). */
  durationStrength: number[];
  /** Chosen TPLHMM slope ridge. */
  lambdaSlope: number[];
}

export interface TrainedModels {
  posture: number[];
  lhmm: { chains: LhmmParams[]; templates: string[] };
  tplhmm: { chains: TplhmmParams[] };
  ctplhmm: CtplhmmParams | null;
  logLik: ModelLogLik;
  choices: TrainingChoices;
}

/** Candidate duration-prior strengths and slope ridges tried on validation (training.md-style grids). */
export const DURATION_STRENGTHS = [0, 10, 100, 1000, 10000] as const;
export const SLOPE_RIDGES = [1e4, 100, 10, 1] as const;
/** Ridge of the slopes when validation is impossible (one episode): the most regularised candidate. */
const DEFAULT_RIDGE = SLOPE_RIDGES[0];

export function coupledSequences(segs: readonly TrainingSegment[]): CoupledSequence[] {
  return segs.map((s) => ({ obs: s.motion, phi: phiRows(s.phi, s.motion[0].length) }));
}

/** CTPLHMM log-likelihood of segments by AIS (one run per segment, `levels` temperatures). */
export function coupledSegmentsLogLik(
  params: CtplhmmParams,
  segments: readonly TrainingSegment[],
  levels: number,
  rng: Rng,
): number {
  const model = compileCoupledModel(params);
  let ll = 0;
  for (const [r, s] of coupledSequences(segments).entries())
    ll += coupledLogLikelihoodAnnealed(model, s, { rng: rng.fork(r), levels, runs: 1 }).mean;
  return ll;
}

/** Trains the three model types of one generator on its segments. */
export function trainGeneratorModels(
  key: GeneratorKey,
  segs: readonly TrainingSegment[],
  options: TrainOptions,
): TrainedModels {
  const quick = options.quick ?? false;
  const emit = options.onLog ?? (() => {});
  const lhmmChains: LhmmParams[] = [];
  const templates: string[] = [];
  const tpChains: TplhmmParams[] = [];
  const tpRidges: number[][][][] = [];
  let llL = 0;
  let llT = 0;
  let frames = 0;
  for (const s of segs) frames += s.motion[0].length;
  const folds = validationFolds(segs);
  const choices: TrainingChoices = {
    folds: !folds ? 'none' : new Set(segs.map((s) => s.subject)).size >= 2 ? 'subjects' : 'episodes',
    cycleFrames: [],
    durationStrength: [],
    lambdaSlope: [],
  };
  const lhmmIter = quick ? 15 : 40;
  for (let c = 0; c < N_STREAMS; c++) {
    const ys = segs.map((s) => s.motion[c]);
    const ctx = segs.map((s) => ({ y: s.motion[c], phi: s.phi }));
    // Template by penalised training LL (plain ML), then the duration prior's strength on validation.
    let fit = fitStreamLhmm(ys, templatesFor(quick), {
      maxIter: lhmmIter,
      screenIter: quick ? 5 : 10,
      tol: 1e-6,
    });
    const cycle = shakeCycleFrames(segs, c);
    let strength = 0;
    if (folds && cycle !== null) {
      const tpl = templateByName(fit.template)!;
      strength = chooseDurationStrength(ys, folds, tpl, cycle, {
        strengths: options.durationStrengths ?? (quick ? [0, 10] : DURATION_STRENGTHS),
        maxIter: quick ? 8 : 12,
      }).chosen;
      if (strength > 0) {
        const candidates = fit.candidates;
        fit = {
          ...fitStreamLhmm(ys, [tpl], {
            maxIter: lhmmIter,
            tol: 1e-6,
            duration: { cycleFrames: cycle, strength },
          }),
          candidates,
        };
      }
    }
    choices.cycleFrames.push(cycle === null ? null : Math.round(cycle * 10) / 10);
    choices.durationStrength.push(strength);
    fit.history.forEach((ll, it) => {
      emit({ key, model: 'lhmm', stream: c, template: fit.template, iteration: it, logLik: ll });
    });
    lhmmChains.push(fit.params);
    templates.push(fit.template);
    llL += fit.logLik;
    const lambdaSlope = folds
      ? chooseRidge(fit.params, ctx, folds, CONTEXT_DIM, {
          lambdas: options.slopeRidges ?? (quick ? [1e4, 1] : SLOPE_RIDGES),
          maxIter: quick ? 2 : 3,
          newtonIter: 2,
        }).chosen
      : DEFAULT_RIDGE;
    choices.lambdaSlope.push(lambdaSlope);
    const gem = trainTplhmm(tplhmmFromLhmm(fit.params, CONTEXT_DIM), ctx, {
      maxIter: quick ? 5 : 15,
      newtonIter: 2,
      tol: 1e-6,
      lambdaSlope,
    });
    gem.history.forEach((ll, it) => {
      emit({ key, model: 'tplhmm', stream: c, iteration: it, logLik: ll });
    });
    tpChains.push(gem.params);
    tpRidges.push(gem.ridge);
    llT += gem.logLik;
  }
  let ctplhmm: CtplhmmParams | null = null;
  let llC: number | null = null;
  if (!options.skipCoupled) {
    const seqs = coupledSequences(segs);
    const rng = new Rng(options.seed).fork(`coupled:${key}`);
    const res = trainCoupled(initCoupled(tpChains), seqs, {
      rng,
      // W keeps the TPLHMM's own (validated) ridge: the coupled M-step adds the coupling, it does not
      // refit the audio slopes and intercepts with less regularisation than the TPLHMM had.
      lambdaW: tpRidges,
      // The coupled helper's defaults (10 MCEM iterations, sample budget) unless quick.
      ...(quick ? { iterations: 3, samples: 5, samplesMin: 2, burnIn: 5 } : {}),
      onIteration: (info) => {
        emit({ key, model: 'ctplhmm', stream: null, iteration: info.iteration, logLik: info.completeLogLik });
        return undefined;
      },
    });
    ctplhmm = res.params;
    const levels = options.aisLevels ?? 0;
    if (levels > 0) llC = coupledSegmentsLogLik(ctplhmm, segs, levels, rng.fork('ais'));
  }
  const posture = Array.from({ length: N_STREAMS }, (_, c) => {
    let sum = 0;
    for (const s of segs) for (const v of s.posture[c]) sum += v;
    return frames > 0 ? sum / frames : 0;
  });
  return {
    posture,
    lhmm: { chains: lhmmChains, templates },
    tplhmm: { chains: tpChains },
    ctplhmm,
    logLik: { lhmm: llL, tplhmm: llT, ctplhmm: llC, frames },
    choices,
  };
}

/** One provenance line per generator: what validation chose, per stream. */
export function choicesNote(key: string, ch: TrainingChoices): string {
  const f = (xs: readonly (number | null)[]) => xs.map((x) => (x === null ? '-' : String(x))).join(',');
  return `${key}: validation ${ch.folds}; shake cycle frames [${f(ch.cycleFrames)}]; duration-prior strength [${f(ch.durationStrength)}]; TPLHMM slope ridge [${f(ch.lambdaSlope)}]`;
}

export interface FallbackDecision {
  key: GeneratorKey;
  to: GeneratorKey;
  reason: string;
}

/**
 * Which generators have enough data, and where the others fall back: same phoneme other intensity, then
 * silence, then the generator with the most data (so synthesis never lacks a model).
 */
export function decideFallbacks(
  stats: ReadonlyMap<GeneratorKey, { segments: number; frames: number }>,
  minSegments: number,
  minFrames: number,
): { trained: GeneratorKey[]; fallbacks: FallbackDecision[] } {
  const ok = (k: GeneratorKey) => {
    const s = stats.get(k);
    return !!s && s.segments >= minSegments && s.frames >= minFrames;
  };
  const trained = GENERATOR_KEYS.filter(ok);
  const fallbacks: FallbackDecision[] = [];
  let richest: GeneratorKey | null = null;
  for (const k of GENERATOR_KEYS)
    if (stats.get(k) && (!richest || stats.get(k)!.frames > stats.get(richest)!.frames)) richest = k;
  for (const k of GENERATOR_KEYS) {
    if (ok(k)) continue;
    const s = stats.get(k) ?? { segments: 0, frames: 0 };
    const reason = `${s.segments} segments / ${s.frames} frames (< ${minSegments} / ${minFrames})`;
    const [phone, intensity] = k.split(':');
    const other = intensity ? `${phone}:${intensity === 'low' ? 'high' : 'low'}` : null;
    if (other && ok(other))
      fallbacks.push({ key: k, to: other, reason: `${reason}; same phone, other intensity` });
    else if (k !== 'sil' && ok('sil')) fallbacks.push({ key: k, to: 'sil', reason: `${reason}; silence` });
    else if (richest && ok(richest))
      fallbacks.push({ key: k, to: richest, reason: `${reason}; generator with the most data` });
    else
      throw new Error(
        `no generator has enough training data (need ${minSegments} segments and ${minFrames} frames)`,
      );
  }
  return { trained, fallbacks };
}

export function groupSegments(segments: readonly TrainingSegment[]): Map<GeneratorKey, TrainingSegment[]> {
  const by = new Map<GeneratorKey, TrainingSegment[]>();
  for (const s of segments) {
    const list = by.get(s.key) ?? [];
    list.push(s);
    by.set(s.key, list);
  }
  return by;
}

export function segmentStats(by: ReadonlyMap<GeneratorKey, TrainingSegment[]>) {
  const stats = new Map<GeneratorKey, { segments: number; frames: number }>();
  for (const [k, list] of by)
    stats.set(k, { segments: list.length, frames: list.reduce((a, s) => a + s.motion[0].length, 0) });
  return stats;
}

/** Trains every generator (sequentially; the CLI parallelises over worker threads) and resolves fallbacks. */
export function trainAllGenerators(
  segments: readonly TrainingSegment[],
  options: TrainOptions,
  onGenerator?: (key: GeneratorKey, done: number, total: number) => void,
  /** Receives one choicesNote line per trained generator (what validation chose). */
  notes?: string[],
): Record<GeneratorKey, GeneratorEntry> {
  const by = groupSegments(segments);
  const stats = segmentStats(by);
  const { trained, fallbacks } = decideFallbacks(stats, options.minSegments ?? 3, options.minFrames ?? 250);
  const out: Record<GeneratorKey, GeneratorEntry> = {};
  trained.forEach((key, n) => {
    const { choices, ...m } = trainGeneratorModels(key, by.get(key)!, options);
    notes?.push(choicesNote(key, choices));
    out[key] = { data: stats.get(key)!, fallback: null, ...m };
    onGenerator?.(key, n + 1, trained.length);
  });
  return assembleGenerators(out, fallbacks, stats);
}

export function assembleGenerators(
  trained: Record<GeneratorKey, GeneratorEntry>,
  fallbacks: readonly FallbackDecision[],
  stats: ReadonlyMap<GeneratorKey, { segments: number; frames: number }>,
): Record<GeneratorKey, GeneratorEntry> {
  const out: Record<GeneratorKey, GeneratorEntry> = {};
  for (const key of GENERATOR_KEYS) {
    if (trained[key]) out[key] = trained[key];
    else {
      const f = fallbacks.find((x) => x.key === key)!;
      out[key] = {
        data: stats.get(key) ?? { segments: 0, frames: 0 },
        fallback: { to: f.to, reason: f.reason },
        posture: null,
        lhmm: null,
        tplhmm: null,
        ctplhmm: null,
        logLik: null,
      };
    }
  }
  return out;
}

/** Exact LHMM / TPLHMM log-likelihood of segments under one generator's models (sum over the 6 streams). */
export function generatorLogLik(
  models: Pick<GeneratorEntry, 'lhmm' | 'tplhmm'>,
  segs: readonly TrainingSegment[],
): { lhmm: number; tplhmm: number; frames: number } {
  let lhmm = 0;
  let tplhmm = 0;
  let frames = 0;
  for (const s of segs) frames += s.motion[0].length;
  for (let c = 0; c < N_STREAMS; c++) {
    lhmm += lhmmLogLik(
      models.lhmm!.chains[c],
      segs.map((s) => s.motion[c]),
    );
    tplhmm += tplhmmLogLik(
      models.tplhmm!.chains[c],
      segs.map((s) => ({ y: s.motion[c], phi: s.phi })),
    );
  }
  return { lhmm, tplhmm, frames };
}

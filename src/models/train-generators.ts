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
import { type CoupledSequence, coupledLogLikelihood, initCoupled, trainCoupled } from './coupled-tplhmm.ts';
import { DEFAULT_TEMPLATES, type EmissionTemplate } from './emission-templates.ts';
import { fitStreamLhmm, lhmmLogLik } from './loop-hmm.ts';
import type { CtplhmmParams, LhmmParams, TplhmmParams } from './model-types.ts';
import { tplhmmFromLhmm, tplhmmLogLik, trainTplhmm } from './tp-loop-hmm.ts';
import { phiRows, type TrainingSegment } from './training-data.ts';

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
  /** Skip the coupled model (CTPLHMM slot left null). */
  skipCoupled?: boolean;
  /** Particles of the coupled model's likelihood estimate on the training data (0 = skip; default 0). */
  pfParticles?: number;
  onLog?: (e: LogEvent) => void;
}

export function templatesFor(quick: boolean): readonly EmissionTemplate[] {
  return quick
    ? DEFAULT_TEMPLATES.filter((t) => t.name === 'mhml4' || t.name === 'sine8x5')
    : DEFAULT_TEMPLATES;
}

export interface TrainedModels {
  posture: number[];
  lhmm: { chains: LhmmParams[]; templates: string[] };
  tplhmm: { chains: TplhmmParams[] };
  ctplhmm: CtplhmmParams | null;
  logLik: ModelLogLik;
}

export function coupledSequences(segs: readonly TrainingSegment[]): CoupledSequence[] {
  return segs.map((s) => ({ obs: s.motion, phi: phiRows(s.phi, s.motion[0].length) }));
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
  let llL = 0;
  let llT = 0;
  let frames = 0;
  for (const s of segs) frames += s.motion[0].length;
  for (let c = 0; c < N_STREAMS; c++) {
    const ys = segs.map((s) => s.motion[c]);
    const fit = fitStreamLhmm(ys, templatesFor(quick), {
      maxIter: quick ? 15 : 40,
      screenIter: quick ? 5 : 10,
      tol: 1e-6,
    });
    fit.history.forEach((ll, it) => {
      emit({ key, model: 'lhmm', stream: c, template: fit.template, iteration: it, logLik: ll });
    });
    lhmmChains.push(fit.params);
    templates.push(fit.template);
    llL += fit.logLik;
    const gem = trainTplhmm(
      tplhmmFromLhmm(fit.params, CONTEXT_DIM),
      segs.map((s) => ({ y: s.motion[c], phi: s.phi })),
      { maxIter: quick ? 5 : 15, newtonIter: 2, tol: 1e-6 },
    );
    gem.history.forEach((ll, it) => {
      emit({ key, model: 'tplhmm', stream: c, iteration: it, logLik: ll });
    });
    tpChains.push(gem.params);
    llT += gem.logLik;
  }
  let ctplhmm: CtplhmmParams | null = null;
  let llC: number | null = null;
  if (!options.skipCoupled) {
    const seqs = coupledSequences(segs);
    const rng = new Rng(options.seed).fork(`coupled:${key}`);
    const res = trainCoupled(initCoupled(tpChains), seqs, {
      rng,
      // The coupled helper's defaults (10 MCEM iterations, sample budget) unless quick.
      ...(quick ? { iterations: 3, samples: 5, samplesMin: 2, burnIn: 5 } : {}),
      onIteration: (info) => {
        emit({ key, model: 'ctplhmm', stream: null, iteration: info.iteration, logLik: info.completeLogLik });
        return undefined;
      },
    });
    ctplhmm = res.params;
    const particles = options.pfParticles ?? 0;
    if (particles > 0) {
      llC = 0;
      for (const [r, s] of seqs.entries())
        llC += coupledLogLikelihood(ctplhmm, s, { particles, rng: rng.fork(`pf:${r}`), runs: 1 }).mean;
    }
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
  };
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
): Record<GeneratorKey, GeneratorEntry> {
  const by = groupSegments(segments);
  const stats = segmentStats(by);
  const { trained, fallbacks } = decideFallbacks(stats, options.minSegments ?? 3, options.minFrames ?? 250);
  const out: Record<GeneratorKey, GeneratorEntry> = {};
  trained.forEach((key, n) => {
    const m = trainGeneratorModels(key, by.get(key)!, options);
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

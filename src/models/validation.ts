/**
 * Choices made on validation data INSIDE the training subjects (never on a held-out subject):
 * - the strength of the LHMM's MAP duration prior (loop-hmm.ts durationPrior), whose mean dwell comes from
 *   the shake's own dead-band mean-crossing rate in the generator's training frames (shakeCycleFrames);
 * - the TPLHMM's slope ridge (tp-loop-hmm.ts lambdaSlope).
 * Folds: leave one training subject out when the generator has data from >= 2 subjects, else odd/even
 * episodes. Each candidate is trained on the other folds and scored by exact log-likelihood per validation
 * segment; the pick is by the one-standard-error rule (Breiman et al. 1984, CART; Hastie, Tibshirani &
 * Friedman, ESL 7.10): the most regularised candidate whose total validation LL is within one standard error
 * (of its paired per-segment difference to the best) of the best. With flat validation LL the prior or
 * ridge decides; where the data clearly prefer a weaker one, they win.
 */
import type { EmissionTemplate } from './emission-templates.ts';
import { forwardBackward, compileTopology } from './forward-backward.ts';
import { durationPrior, lhmmFromTemplate, lhmmLogEmissions, streamRange, trainLhmm } from './loop-hmm.ts';
import { loopSuccessors } from './loop-topology.ts';
import type { LhmmParams } from './model-types.ts';
import { type ContextSequence, tplhmmFromLhmm, tplhmmSequenceLogLiks, trainTplhmm } from './tp-loop-hmm.ts';

export interface FoldSegment {
  subject: string;
  episode: string;
}

/** Fold index of every segment (LOSO over subjects, else odd/even episodes); null when < 2 folds. */
export function validationFolds(segs: readonly FoldSegment[]): { fold: Int32Array; nFolds: number } | null {
  const subjects = [...new Set(segs.map((s) => s.subject))].sort();
  if (subjects.length >= 2)
    return { fold: Int32Array.from(segs, (s) => subjects.indexOf(s.subject)), nFolds: subjects.length };
  const episodes = [...new Set(segs.map((s) => s.episode))].sort();
  if (episodes.length < 2) return null;
  return { fold: Int32Array.from(segs, (s) => episodes.indexOf(s.episode) % 2), nFolds: 2 };
}

export interface Candidate<T> {
  value: T;
  /** Total validation LL. */
  logLik: number;
}

export interface ValidationChoice<T> {
  chosen: T;
  /** Candidates in the order given (most regularised first), with their validation LL. */
  candidates: Candidate<T>[];
  /** Standard error used by the rule (nats). */
  se: number;
  frames: number;
}

/**
 * One-standard-error rule over candidates ordered from most to least regularised; perSegment[c][r] = LL of
 * validation segment r under candidate c.
 */
export function oneStandardErrorRule(perSegment: readonly Float64Array[]): { index: number; se: number } {
  const totals = perSegment.map((v) => v.reduce((a, b) => a + b, 0));
  let best = 0;
  for (let c = 1; c < totals.length; c++) if (totals[c] > totals[best]) best = c;
  const R = perSegment[best].length;
  const seOf = (c: number) => {
    if (R < 2) return 0;
    let m = 0;
    for (let r = 0; r < R; r++) m += perSegment[best][r] - perSegment[c][r];
    m /= R;
    let v = 0;
    for (let r = 0; r < R; r++) v += (perSegment[best][r] - perSegment[c][r] - m) ** 2;
    return Math.sqrt((v / (R - 1)) * R);
  };
  for (let c = 0; c < best; c++) {
    const se = seOf(c);
    if (totals[c] >= totals[best] - se) return { index: c, se };
  }
  return { index: best, se: 0 };
}

/** Per-sequence exact LHMM log-likelihoods. */
export function lhmmSequenceLogLiks(params: LhmmParams, seqs: readonly ArrayLike<number>[]): Float64Array {
  const topo = compileTopology(params.succ);
  const trans = new Float64Array(topo.nnz);
  for (let i = 0, e = 0; i < params.nStates; i++) for (const a of params.A[i]) trans[e++] = a;
  const logB = lhmmLogEmissions(params, seqs);
  return Float64Array.from(seqs, (y, r) =>
    y.length === 0 ? 0 : forwardBackward(topo, params.pi, logB[r], y.length, trans, 0).logLik,
  );
}

/**
 * Frames per shake cycle of a stream over a generator's training segments: 2 x frames / dead-band mean
 * crossings in them (training-data.ts shakeCrossings, counted over whole episodes). null without crossings.
 */
export function shakeCycleFrames(
  segs: readonly { motion: ArrayLike<number>[]; crossings: number[] }[],
  c: number,
): number | null {
  let frames = 0;
  let crossings = 0;
  for (const s of segs) {
    frames += s.motion[c].length;
    crossings += s.crossings[c];
  }
  return crossings > 0 ? (2 * frames) / crossings : null;
}

export interface DurationValidationOptions {
  strengths: readonly number[];
  maxIter: number;
  tol?: number;
}

/**
 * Validated strength of the duration prior for one stream and the generator's chosen template (the template is
 * fixed here; the range of each fold's chain is the fold's own). Candidates in `strengths` order must go from
 * least to most regularised; they are tried most regularised first for the rule.
 */
export function chooseDurationStrength(
  seqs: readonly ArrayLike<number>[],
  folds: { fold: Int32Array; nFolds: number },
  template: EmissionTemplate,
  cycleFrames: number,
  options: DurationValidationOptions,
): ValidationChoice<number> {
  const order = [...options.strengths].sort((a, b) => b - a);
  return validateInFolds(
    order,
    seqs,
    folds,
    (y) => y.length,
    (tr) => {
      const { lo, hi } = streamRange(tr);
      const init = lhmmFromTemplate(template, lo, hi);
      const dwell = new Array<number>(template.nStates).fill(cycleFrames / template.nStates);
      return (strength, validation) => {
        const prior =
          strength > 0 ? durationPrior(loopSuccessors(template.nStates), dwell, strength) : undefined;
        const fit = trainLhmm(init, tr, { maxIter: options.maxIter, tol: options.tol ?? 1e-6, prior });
        return lhmmSequenceLogLiks(fit.params, validation);
      };
    },
  );
}

export interface RidgeValidationOptions {
  /** Slope ridges to try (any order). */
  lambdas: readonly number[];
  maxIter: number;
  newtonIter: number;
  lambdaBias?: number;
}

/**
 * Validated slope ridge of one stream's TPLHMM. Each fold's GEM starts from `lhmm` (trained on all training
 * folds: the same start for every candidate, so the comparison between ridges stays fair) and runs the path
 * from the largest ridge down, warm-started.
 */
export function chooseRidge(
  lhmm: LhmmParams,
  seqs: readonly ContextSequence[],
  folds: { fold: Int32Array; nFolds: number },
  featureDim: number,
  options: RidgeValidationOptions,
): ValidationChoice<number> {
  const order = [...options.lambdas].sort((a, b) => b - a);
  return validateInFolds(
    order,
    seqs,
    folds,
    (s) => s.y.length,
    (tr) => {
      const start = tplhmmFromLhmm(lhmm, featureDim);
      let params = start;
      return (lambdaSlope, validation) => {
        // The ridge is centred on the LHMM start (not on the previous path point); only the iterate is warm.
        const fit = trainTplhmm(params, tr, {
          maxIter: options.maxIter,
          newtonIter: options.newtonIter,
          lambdaSlope,
          lambdaBias: options.lambdaBias,
          priorCenter: start,
        });
        params = fit.params;
        return tplhmmSequenceLogLiks(params, validation);
      };
    },
  );
}

/**
 * The fold loop both validations share: for each fold, `fold(train)` prepares a scorer that is called with
 * every candidate in `order` (in that order, so a scorer may warm-start) and returns the validation
 * segments' log-likelihoods; then the one-standard-error rule picks a candidate.
 */
function validateInFolds<T, S>(
  order: readonly T[],
  seqs: readonly S[],
  folds: { fold: Int32Array; nFolds: number },
  length: (s: S) => number,
  fold: (train: S[]) => (candidate: T, validation: S[]) => ArrayLike<number>,
): ValidationChoice<T> {
  const perSegment = order.map(() => new Float64Array(seqs.length));
  let frames = 0;
  for (const s of seqs) frames += length(s);
  for (let f = 0; f < folds.nFolds; f++) {
    const tr = seqs.filter((_, r) => folds.fold[r] !== f);
    const vaIdx = seqs.map((_, r) => r).filter((r) => folds.fold[r] === f);
    if (tr.length === 0 || vaIdx.length === 0) continue;
    const score = fold(tr);
    const validation = vaIdx.map((r) => seqs[r]);
    order.forEach((candidate, c) => {
      const ll = score(candidate, validation);
      vaIdx.forEach((r, k) => {
        perSegment[c][r] = ll[k];
      });
    });
  }
  const { index, se } = oneStandardErrorRule(perSegment);
  return {
    chosen: order[index],
    candidates: order.map((value, c) => ({ value, logLik: perSegment[c].reduce((a, b) => a + b, 0) })),
    se,
    frames,
  };
}

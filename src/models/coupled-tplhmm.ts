/**
 * Coupled TPLHMM (paper section 3, "Isolated and joint modeling"; algorithms.md 3): the 6 stream
 * TPLHMMs coupled so that each stream's next state depends on its own previous state, on the speech
 * features phi_t AND on the previous states of the other streams:
 *   P(s^c_t = j | S_{t-1}, phi_t) = softmax over j in succ_c(s^c_{t-1}) of
 *                                   W_c[s^c_{t-1}][j] . phi_t + sum_{d != c} U[c][d][s^d_{t-1}][j].
 * This is the log-linear form of Brand's normalised product of pairwise conditionals (3.1, 3.3): W
 * keeps each stream's TPLHMM with its loop-topology zeros, U[c][d] is an N_d x N_c table of
 * log-compatibilities. U = 0 is exactly the 6 independent TPLHMMs (initCoupled).
 *
 * Why an approximation, and which one (algorithms.md 3.1-3.2):
 *  - Exact EM needs the product state space: N^C joint states with a dense joint transition,
 *    O(T N^{2C}) -- 10^12 per frame for N = 10, C = 6. We use it only as the test reference for
 *    C = 2-3, N = 3-4 (coupled/exact-product.ts).
 *  - Brand's N-heads is a deterministic MAP heuristic without posteriors or a likelihood, so it cannot
 *    be checked against exact inference; we do not use it.
 *  - Structured mean field under-estimates the cross-stream correlation, which is exactly what the
 *    chi-square / NMI evaluation measures; not used.
 *  - Instead: Monte Carlo EM (coupled/mcem.ts) with blocked Gibbs sampling that redraws one whole
 *    stream at a time by forward-filtering backward-sampling from its exact conditional
 *    (coupled/gibbs-ffbs.ts). The only approximation is Monte Carlo error in the E-step, which shrinks
 *    with the number of kept samples; the M-step (coupled/mstep.ts) is the soft-target softmax
 *    regression of 2.3 with one-hot parent features, solved by L-BFGS (coupled/lbfgs.ts).
 *  - The likelihood is estimated by the fully adapted particle filter (3.5; coupled/particle-filter.ts),
 *    whose proposal is exact for this model, or by annealed importance sampling from the exactly known
 *    independent model (coupled/annealed.ts). Trained loop HMMs have rare back-moves (~1e-6) and states
 *    sharing one Gaussian, where the filter degenerates far below the truth (tests/models/coupled/
 *    inference.test.ts shows a case); use coupledLogLikelihoodAnnealed for held-out comparisons.
 *  - Synthesis is ancestral sampling, O(C^2 N) per frame.
 * Start distributions and the (hand-set, paper section 3) emission Gaussians stay as in the TPLHMMs.
 */
import { FormatError } from '../core/errors.ts';
import type { Rng } from '../core/prng.ts';
import { ancestralPath, transitionProbabilities } from './coupled/ancestral.ts';
import { annealedLogWeight, annealingLadder, independentLogLik } from './coupled/annealed.ts';
import { exactPosterior } from './coupled/exact-product.ts';
import { ffbsChain, gibbsSweep, initialPaths, makeWorkspace } from './coupled/gibbs-ffbs.ts';
import { type McemIterationInfo, runMcem } from './coupled/mcem.ts';
import { ExampleBuilder, mStep } from './coupled/mstep.ts';
import { particleLogLikelihood } from './coupled/particle-filter.ts';
import {
  type CoupledStructure,
  compileChain,
  compileCoupled,
  prepareSequence,
  refreshOwnFactors,
  toParams,
} from './coupled/structure.ts';
import type { CtplhmmParams, TplhmmParams } from './model-types.ts';

export type { McemIterationInfo } from './coupled/mcem.ts';

/** One training / evaluation sequence: obs[c] has T values of stream c; phi[t] is frame t's feature vector. */
export interface CoupledSequence {
  obs: Float64Array[];
  /** phi[t][0] = 1 (bias); null = bias-only features. */
  phi: Float64Array[] | null;
}

/** A validated, typed-array form of CtplhmmParams for repeated calls (e.g. synthesis of many segments). */
export interface CoupledModel {
  readonly kind: 'compiled-ctplhmm';
  readonly structure: CoupledStructure;
}

export function compileCoupledModel(params: CtplhmmParams): CoupledModel {
  return { kind: 'compiled-ctplhmm', structure: compileCoupled(params) };
}

function structureOf(model: CtplhmmParams | CoupledModel): CoupledStructure {
  return 'kind' in model && model.kind === 'compiled-ctplhmm'
    ? model.structure
    : compileCoupled(model as CtplhmmParams);
}

/** U = 0: exactly the independent TPLHMMs (algorithms.md 3.3 "Initialise"). */
export function initCoupled(chains: TplhmmParams[]): CtplhmmParams {
  for (let c = 0; c < chains.length; c++) compileChain(chains[c], `.chains[${c}]`);
  const U = chains.map((_, c) =>
    chains.map((chd, d) =>
      d === c ? [] : Array.from({ length: chd.nStates }, () => new Array<number>(chains[c].nStates).fill(0)),
    ),
  );
  return { chains: structuredClone(chains), U };
}

export interface TrainCoupledOptions {
  /** MCEM iterations (default 10). */
  iterations?: number;
  /** Gibbs sweeps before the first iteration's samples (default 20). */
  burnIn?: number;
  /** Gibbs sweeps between later iterations' sample sets (default 3). */
  sweeps?: number;
  /** Kept sweeps in the last iteration; they grow linearly from `samplesMin` (defaults 30 and 5). */
  samples?: number;
  samplesMin?: number;
  /**
   * Cap on kept frame-samples per iteration (default 100000): with many frames the M-step's Monte Carlo
   * error is already small, so K is lowered to max(2, round(sampleBudget / frames)) when that is smaller.
   */
  sampleBudget?: number;
  /**
   * Ridge on U in expected-count units (default 10). algorithms.md 3.3 suggests about 1; on the simulated
   * corpus (held-out subject s3, AIS likelihood) 1 overfitted (ne:low -2.8 nats, a:low -6.4) while 10 was
   * the best of {1, 3, 10, 30} (ne:low +4.8, a:low -0.9).
   */
  lambdaU?: number;
  /**
   * Ridge pulling W towards the initial (TPLHMM) W (default 0.1), or per chain one value per W entry
   * (lambdaW[c][i][k][d], the shape of chains[c].W), e.g. the TPLHMM's own ridge (GemFit.ridge).
   */
  lambdaW?: number | number[][][][];
  /** Keep U fixed (the U = 0 sanity run). */
  fixU?: boolean;
  /** Stop once the M-step's relative gain is below this, after `minIterations` (defaults 1e-4 and 3). */
  tol?: number;
  minIterations?: number;
  /** L-BFGS iterations per chain in each M-step (default 10; warm-started, GEM only needs an increase). */
  mStepIterations?: number;
  rng: Rng;
  /**
   * Called after every iteration with the log entry and a getter of the current parameters; return
   * 'stop' to end training (e.g. on a plateau of a held-out likelihood, algorithms.md 3.3 step 4).
   */
  onIteration?: (info: McemIterationInfo, current: () => CtplhmmParams) => 'stop' | undefined;
}

export interface TrainCoupledResult {
  params: CtplhmmParams;
  log: McemIterationInfo[];
}

function flatLambdaW(l: number | number[][][][]): number | Float64Array[] {
  return typeof l === 'number' ? l : l.map((ch) => Float64Array.from(ch.flat(2)));
}

/** Monte Carlo EM (algorithms.md 3.3) from `init` (usually initCoupled of the trained TPLHMMs). */
export function trainCoupled(
  init: CtplhmmParams,
  sequences: CoupledSequence[],
  options: TrainCoupledOptions,
): TrainCoupledResult {
  const m = compileCoupled(init);
  // Empty segments carry no information; anything else malformed is a FormatError.
  const seqs = sequences.flatMap((s, r) =>
    Array.isArray(s.obs) && s.obs.length === m.C && s.obs.every((o) => o && o.length === 0)
      ? []
      : [prepareSequence(m, s.obs, s.phi, `CoupledSequence[${r}]`)],
  );
  const iterations = options.iterations ?? 10;
  const frames = seqs.reduce((a, q) => a + q.T, 0);
  const budgetK = Math.max(2, Math.round((options.sampleBudget ?? 100_000) / Math.max(1, frames)));
  const samples = Math.max(1, Math.min(options.samples ?? 30, budgetK));
  const log = runMcem(m, seqs, {
    iterations,
    burnIn: options.burnIn ?? 20,
    sweeps: options.sweeps ?? 3,
    samples,
    samplesMin: Math.max(1, Math.min(samples, options.samplesMin ?? 5)),
    lambdaW: flatLambdaW(options.lambdaW ?? 0.1),
    lambdaU: options.lambdaU ?? 10,
    fixU: options.fixU ?? false,
    tol: options.tol ?? 1e-4,
    minIterations: options.minIterations ?? 3,
    mStepIterations: options.mStepIterations ?? 10,
    rng: options.rng,
    onIteration: options.onIteration
      ? (info, current) => options.onIteration!(info, () => toParams(current(), init))
      : undefined,
  });
  return { params: toParams(m, init), log };
}

/**
 * Ancestral sampling of the joint state path for synthesis: returns one Int32Array of T states per
 * stream. phi null = bias-only features (text-only input). `initStates` fixes the states of frame 0
 * (e.g. the state nearest the previous segment's end); otherwise s^c_0 ~ pi_c. Deterministic for a seed.
 */
export function sampleCoupledStates(
  params: CtplhmmParams | CoupledModel,
  phi: Float64Array[] | null,
  T: number,
  rng: Rng,
  initStates?: Int32Array,
): Int32Array[] {
  const m = structureOf(params);
  if (phi && phi.length < T)
    throw new FormatError('features', 'phi', `at least ${T} frames`, String(phi.length));
  if (initStates) {
    if (initStates.length !== m.C)
      throw new FormatError('initStates', 'length', `${m.C} states`, String(initStates.length));
    for (let c = 0; c < m.C; c++)
      if (!(initStates[c] >= 0 && initStates[c] < m.chains[c].N))
        throw new FormatError(
          'initStates',
          `[${c}]`,
          `state in [0, ${m.chains[c].N})`,
          String(initStates[c]),
        );
  }
  return ancestralPath(m, phi, T, rng, initStates);
}

/** P(s^c_t = succ_c(prev_c)[k] | S_{t-1} = prev, phi_t), k over the successor list. */
export function coupledTransitionProbabilities(
  params: CtplhmmParams | CoupledModel,
  c: number,
  prev: ArrayLike<number>,
  phi: ArrayLike<number> | null,
): Float64Array {
  return transitionProbabilities(structureOf(params), c, prev, phi);
}

export interface LikelihoodEstimate {
  /** Mean over runs of the particle-filter log-likelihood estimate. */
  mean: number;
  /** Standard deviation over runs (the Monte Carlo error of one run). */
  sd: number;
  runs: number[];
}

/** Held-out log-likelihood by the fully adapted particle filter (algorithms.md 3.5), `runs` seeds (default 5). */
export function coupledLogLikelihood(
  params: CtplhmmParams | CoupledModel,
  seq: CoupledSequence,
  options: { particles: number; rng: Rng; runs?: number },
): LikelihoodEstimate {
  const m = structureOf(params);
  const frames = prepareSequence(m, seq.obs, seq.phi);
  const nRuns = Math.max(1, options.runs ?? 5);
  const M = Math.max(1, Math.floor(options.particles));
  const runs: number[] = [];
  for (let r = 0; r < nRuns; r++) runs.push(particleLogLikelihood(m, frames, M, options.rng.fork(`pf-${r}`)));
  const mean = runs.reduce((a, b) => a + b, 0) / nRuns;
  const sd = nRuns > 1 ? Math.sqrt(runs.reduce((a, b) => a + (b - mean) ** 2, 0) / (nRuns - 1)) : 0;
  return { mean, sd, runs };
}

/** Exact log-likelihood of the chains as independent TPLHMMs (U ignored): the sum of stream LLs. */
export function independentLogLikelihood(params: CtplhmmParams | CoupledModel, seq: CoupledSequence): number {
  const m = structureOf(params);
  return independentLogLik(m, prepareSequence(m, seq.obs, seq.phi));
}

export interface AnnealedEstimate extends LikelihoodEstimate {
  /** Exact log-likelihood of the independent TPLHMMs (the AIS start, U = 0). */
  independent: number;
  /** log p0 + log mean_r w_r: the pooled estimate (p(y) unbiased; less biased in log than `mean`). */
  pooled: number;
}

/**
 * Log-likelihood by annealed importance sampling from the independent TPLHMMs (U = 0, exact) to the
 * coupled model (coupled/annealed.ts): `levels` temperatures (default 50) with `sweepsPerLevel` blocked
 * Gibbs sweeps each (default 1), `runs` independent runs (default 5). Prefer it to the particle filter for
 * trained loop models, whose rare transitions make the filter degenerate (see annealed.ts).
 */
export function coupledLogLikelihoodAnnealed(
  params: CtplhmmParams | CoupledModel,
  seq: CoupledSequence,
  options: { rng: Rng; levels?: number; runs?: number; sweepsPerLevel?: number },
): AnnealedEstimate {
  const m = structureOf(params);
  const frames = prepareSequence(m, seq.obs, seq.phi);
  const independent = independentLogLik(m, frames);
  const ladder = annealingLadder(m, options.levels ?? 50);
  const nRuns = Math.max(1, options.runs ?? 5);
  const logW: number[] = [];
  for (let r = 0; r < nRuns; r++)
    logW.push(annealedLogWeight(ladder, frames, options.rng.fork(`ais-${r}`), options.sweepsPerLevel ?? 1));
  const runs = logW.map((w) => independent + w);
  const mean = runs.reduce((a, b) => a + b, 0) / nRuns;
  const sd = nRuns > 1 ? Math.sqrt(runs.reduce((a, b) => a + (b - mean) ** 2, 0) / (nRuns - 1)) : 0;
  const mx = Math.max(...logW);
  const pooled = independent + mx + Math.log(logW.reduce((a, w) => a + Math.exp(w - mx), 0) / nRuns);
  return { mean, sd, runs, independent, pooled };
}

export interface CoupledMarginals {
  /** gamma[c][t*N_c + i] ~= P(s^c_t = i | y). */
  gamma: Float64Array[];
  /** cooc[c][d][a*N_d + b] ~= sum_t P(s^c_t = a, s^d_t = b | y), for c < d (others null). */
  cooc: (Float64Array | null)[][];
}

/**
 * Posterior marginals by blocked Gibbs (burnIn sweeps, then `samples` kept sweeps). raoBlackwell (default
 * true) averages each stream's exact conditional smoothed occupancies instead of sampled indicators.
 */
export function coupledPosteriorMarginals(
  params: CtplhmmParams | CoupledModel,
  seq: CoupledSequence,
  options: { samples: number; burnIn?: number; rng: Rng; raoBlackwell?: boolean },
): CoupledMarginals {
  const m = structureOf(params);
  const frames = prepareSequence(m, seq.obs, seq.phi);
  const { T } = frames;
  const C = m.C;
  const ws = makeWorkspace(m, T);
  const rng = options.rng;
  const states = initialPaths(m, frames, rng.fork('init'), ws);
  const order = new Int32Array(C);
  const burn = options.burnIn ?? 20;
  for (let b = 0; b < burn; b++) gibbsSweep(m, frames, states, rng, ws, order);
  const K = Math.max(1, options.samples);
  const rb = options.raoBlackwell ?? true;
  const gamma = m.chains.map((ch) => new Float64Array(T * ch.N));
  const cooc: (Float64Array | null)[][] = [];
  for (let c = 0; c < C; c++) {
    cooc.push([]);
    for (let d = 0; d < C; d++) cooc[c].push(d > c ? new Float64Array(m.chains[c].N * m.chains[d].N) : null);
  }
  for (let k = 0; k < K; k++) {
    if (rb) {
      for (let c = 0; c < C; c++) order[c] = c;
      for (let c = C - 1; c > 0; c--) {
        const q = rng.int(c + 1);
        [order[c], order[q]] = [order[q], order[c]];
      }
      for (let q = 0; q < C; q++) ffbsChain(m, frames, states, order[q], rng, ws, true, gamma[order[q]]);
    } else {
      gibbsSweep(m, frames, states, rng, ws, order);
      for (let c = 0; c < C; c++) {
        const N = m.chains[c].N;
        for (let t = 0; t < T; t++) gamma[c][t * N + states[c][t]] += 1;
      }
    }
    for (let c = 0; c < C; c++)
      for (let d = c + 1; d < C; d++) {
        const tab = cooc[c][d]!;
        const Nd = m.chains[d].N;
        for (let t = 0; t < T; t++) tab[states[c][t] * Nd + states[d][t]] += 1;
      }
  }
  for (const g of gamma) for (let q = 0; q < g.length; q++) g[q] /= K;
  for (const row of cooc) for (const tab of row) if (tab) for (let q = 0; q < tab.length; q++) tab[q] /= K;
  return { gamma, cooc };
}

/** Exact posterior in the product space (small models only: prod N_c <= 4096). */
export function exactCoupledPosterior(
  params: CtplhmmParams | CoupledModel,
  seq: CoupledSequence,
): { logLik: number } & CoupledMarginals {
  const m = structureOf(params);
  return exactPosterior(m, prepareSequence(m, seq.obs, seq.phi));
}

/**
 * Exact EM in the product space (the reference of algorithms.md 3.6 item 2): exact joint xi in the
 * E-step, the same penalised M-step as MCEM. Returns the exact log-likelihood before each M-step.
 */
export function exactCoupledEM(
  init: CtplhmmParams,
  sequences: CoupledSequence[],
  options: {
    iterations: number;
    lambdaU?: number;
    lambdaW?: number;
    fixU?: boolean;
    mStepIterations?: number;
  },
): { params: CtplhmmParams; logLik: number[] } {
  const m = compileCoupled(init);
  const seqs = sequences.map((s, r) => prepareSequence(m, s.obs, s.phi, `CoupledSequence[${r}]`));
  const W0 = m.chains.map((ch) => Float64Array.from(ch.W));
  const logLik: number[] = [];
  for (let it = 0; it < options.iterations; it++) {
    const builder = new ExampleBuilder(m);
    let ll = 0;
    seqs.forEach((s, r) => {
      ll += exactPosterior(m, s, builder, r).logLik;
    });
    logLik.push(ll);
    mStep(m, builder.build(), {
      lambdaW: options.lambdaW ?? 0.1,
      lambdaU: options.lambdaU ?? 10,
      W0,
      fixU: options.fixU,
      maxIter: options.mStepIterations,
    });
    for (const s of seqs) refreshOwnFactors(m, s);
  }
  return { params: toParams(m, init), logLik };
}

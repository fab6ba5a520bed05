/**
 * Loop HMM (paper section 3, "Modelling Shaking Motion with a Loop HMM"): one chain per stream, loop
 * topology (loop-topology.ts), fixed interval Gaussians assigned by an emission template, transitions
 * and start distribution learned by Baum-Welch over many sequences (../shared/algorithms.md 1.3).
 * Transitions outside the topology do not exist in the parameter arrays, so they stay exactly zero.
 */
import type { LhmmParams } from './model-types.ts';
import { type EmissionTemplate, DEFAULT_TEMPLATES } from './emission-templates.ts';
import {
  compileTopology,
  flattenRows,
  forwardBackward,
  forwardBackwardScaled,
  scaleEmissions,
  type Topology,
  unflattenRows,
} from './forward-backward.ts';
import { gaussianLogEmissions, intervalGaussians } from './gaussian.ts';
import { loopInitialTransitions, loopSuccessors } from './loop-topology.ts';

/** Robust value range of a set of sequences: [q, 1 - q] quantiles, widened when degenerate. */
export function streamRange(sequences: readonly ArrayLike<number>[], q = 0.01): { lo: number; hi: number } {
  let n = 0;
  for (const s of sequences) n += s.length;
  const all = new Float64Array(n);
  let o = 0;
  for (const s of sequences) for (let i = 0; i < s.length; i++) all[o++] = s[i];
  if (n === 0) return { lo: -1, hi: 1 };
  all.sort();
  const lo = all[Math.floor(q * (n - 1))];
  const hi = all[Math.ceil((1 - q) * (n - 1))];
  if (hi - lo < 1e-3) return { lo: lo - 0.5e-3, hi: hi + 0.5e-3 };
  return { lo, hi };
}

/** An untrained LHMM with the template's emissions on [lo, hi] and the default loop transitions. */
export function lhmmFromTemplate(template: EmissionTemplate, lo: number, hi: number): LhmmParams {
  const g = intervalGaussians(lo, hi, template.nIntervals);
  const succ = template.succ ?? loopSuccessors(template.nStates);
  return {
    nStates: template.nStates,
    succ,
    means: template.assign.map((k) => g.means[k]),
    sds: template.assign.map((k) => g.sds[k]),
    pi: Array.from({ length: template.nStates }, () => 1 / template.nStates),
    A: loopInitialTransitions(succ),
  };
}

export interface BaumWelchOptions {
  maxIter?: number;
  /** Stop when the relative LL improvement is below tol. */
  tol?: number;
  /** Floor of every allowed a_ij and pi_i (rows renormalised). */
  minProb?: number;
  /**
   * Box constraints of the loop (paper section 3: "the transition probability from one state to the
   * previous state [should] be very small so that a likely state sequence will depict the entire chain"):
   * a_back <= maxBack and a_next >= minNext (k = 2 and k = 1 in loopSuccessors order). The M-step then
   * maximises the expected log-likelihood under these bounds exactly (boxedMultinomial), so Baum-Welch
   * stays monotone. Without them EM often runs the shake backwards through mirrored states or parks in
   * an absorbing state. Defaults 0.05 and 0.05; pass 0 and 1 to disable.
   */
  maxBack?: number;
  minNext?: number;
  /** Learn pi (else keep it). */
  learnPi?: boolean;
  /**
   * MAP Baum-Welch: a Dirichlet prior on each state's transition row, given as pseudo-counts
   * prior[i][k] >= 0 (the Dirichlet parameters minus 1) in succ[i] order. The M-step then maximises
   * sum_k (xi_ik + prior_ik) log a_ik under the same bounds, so EM climbs LL + log prior (`objective`).
   * durationPrior() builds one from a target dwell time per state.
   */
  prior?: readonly (readonly number[])[];
  onIteration?: (iteration: number, logLik: number) => void;
}

/**
 * Pseudo-counts of a Dirichlet prior whose mean row makes state i last `dwell[i]` frames on average
 * (a_self = 1 - 1/dwell, a_next = 1/dwell, a_back = 0), with `strength` pseudo-transitions per state.
 */
export function durationPrior(
  succ: readonly (readonly number[])[],
  dwell: ArrayLike<number>,
  strength: number,
): number[][] {
  return succ.map((row, i) => {
    if (row.length === 1) return [0];
    const d = Math.max(1, dwell[i]);
    return row.map((_, k) => (k === 0 ? strength * (1 - 1 / d) : k === 1 ? strength / d : 0));
  });
}

/** log p(A) of the prior up to a constant: sum prior_ik log a_ik. */
export function priorLogDensity(
  prior: readonly (readonly number[])[],
  A: readonly (readonly number[])[],
): number {
  let s = 0;
  for (let i = 0; i < prior.length; i++)
    for (let k = 0; k < prior[i].length; k++) if (prior[i][k] > 0) s += prior[i][k] * Math.log(A[i][k]);
  return s;
}

export interface LhmmFit {
  params: LhmmParams;
  /** Total log-likelihood of the returned parameters over all sequences. */
  logLik: number;
  /** LL before each M-step (history[0] = the start), then the final LL. */
  history: number[];
  /** LL + log prior at the same points (equals history without a prior); never decreases. */
  objectiveHistory: number[];
  iterations: number;
}

/** log b for each sequence under fixed emissions (computed once; emissions never change). */
export function lhmmLogEmissions(
  params: { means: number[]; sds: number[] },
  sequences: readonly ArrayLike<number>[],
) {
  return sequences.map((y) => gaussianLogEmissions(y, params.means, params.sds));
}

export function lhmmLogLik(params: LhmmParams, sequences: readonly ArrayLike<number>[]): number {
  const topo = compileTopology(params.succ);
  const trans = flattenRows(topo, params.A);
  let ll = 0;
  const logB = lhmmLogEmissions(params, sequences);
  for (let r = 0; r < sequences.length; r++) {
    ll += forwardBackward(topo, params.pi, logB[r], sequences[r].length, trans, 0).logLik;
  }
  return ll;
}

/**
 * argmax sum_k c_k log p_k over the simplex with lo_k <= p_k <= hi_k: coordinates at an active bound are
 * fixed and the free ones share the remaining mass in proportion to their counts (KKT), found by adding
 * violated bounds until none is left (K <= 3 here). Assumes sum(lo) <= 1 <= sum(hi).
 */
export function boxedMultinomial(
  counts: ArrayLike<number>,
  lo: ArrayLike<number>,
  hi: ArrayLike<number>,
): Float64Array {
  const K = counts.length;
  const p = new Float64Array(K);
  const fixed = new Uint8Array(K);
  for (let pass = 0; pass <= K; pass++) {
    let mass = 1;
    let free = 0;
    for (let k = 0; k < K; k++) if (fixed[k]) mass -= p[k];
    for (let k = 0; k < K; k++) if (!fixed[k]) free += Math.max(counts[k], 0);
    let nFree = 0;
    for (let k = 0; k < K; k++) if (!fixed[k]) nFree++;
    for (let k = 0; k < K; k++)
      if (!fixed[k]) p[k] = free > 0 ? (mass * Math.max(counts[k], 0)) / free : mass / Math.max(nFree, 1);
    let changed = false;
    for (let k = 0; k < K; k++) {
      if (fixed[k]) continue;
      if (p[k] > hi[k]) {
        p[k] = hi[k];
        fixed[k] = 1;
        changed = true;
      } else if (p[k] < lo[k]) {
        p[k] = lo[k];
        fixed[k] = 1;
        changed = true;
      }
    }
    if (!changed) break;
  }
  return p;
}

/**
 * M-step rows (algorithms.md 1.3): per source state, the expected counts normalised under the floor minProb
 * and the loop bounds (maxBack on k = 2, minNext on k = 1).
 */
export function normaliseRows(
  topo: Topology,
  counts: Float64Array,
  minProb: number,
  maxBack = 1,
  minNext = 0,
): Float64Array {
  const out = new Float64Array(topo.nnz);
  const lo = new Float64Array(3);
  const hi = new Float64Array(3);
  for (let i = 0; i < topo.nStates; i++) {
    const a = topo.rowStart[i];
    const K = topo.rowStart[i + 1] - a;
    if (K === 1) {
      out[a] = 1;
      continue;
    }
    const c = counts.subarray(a, a + K);
    for (let k = 0; k < K; k++) {
      lo[k] = k === 1 ? Math.max(minProb, minNext) : minProb;
      hi[k] = k === 2 ? Math.max(minProb, maxBack) : 1;
    }
    const p =
      K <= 3
        ? boxedMultinomial(c, lo.subarray(0, K), hi.subarray(0, K))
        : boxedMultinomial(c, new Float64Array(K).fill(minProb), new Float64Array(K).fill(1));
    for (let k = 0; k < K; k++) out[a + k] = p[k];
  }
  return out;
}

/** Baum-Welch for transitions (and pi) with fixed emissions, over multiple sequences. */
export function trainLhmm(
  init: LhmmParams,
  sequences: readonly ArrayLike<number>[],
  options: BaumWelchOptions = {},
): LhmmFit {
  const maxIter = options.maxIter ?? 100;
  const tol = options.tol ?? 1e-6;
  const minProb = options.minProb ?? 1e-6;
  const maxBack = options.maxBack ?? 0.05;
  const minNext = options.minNext ?? 0.05;
  const learnPi = options.learnPi ?? true;
  const topo = compileTopology(init.succ);
  const N = topo.nStates;
  const scaled = lhmmLogEmissions(init, sequences).map((lb, r) => scaleEmissions(lb, sequences[r].length, N));
  let trans = flattenRows(topo, init.A);
  const prior = options.prior ? flattenRows(topo, options.prior) : null;
  const pi = Float64Array.from(init.pi);
  const history: number[] = [];
  const objectiveHistory: number[] = [];
  let iterations = 0;
  let prev = Number.NEGATIVE_INFINITY;
  for (;;) {
    const xi = new Float64Array(topo.nnz);
    const pi1 = new Float64Array(N);
    let ll = 0;
    let used = 0;
    for (let r = 0; r < sequences.length; r++) {
      const T = sequences[r].length;
      if (T === 0) continue;
      const fb = forwardBackwardScaled(topo, pi, scaled[r], T, trans, 0, { xiSum: xi });
      if (!Number.isFinite(fb.logLik)) continue;
      ll += fb.logLik;
      used++;
      for (let j = 0; j < N; j++) pi1[j] += fb.gamma[j];
    }
    let obj = ll;
    if (prior) for (let e = 0; e < topo.nnz; e++) if (prior[e] > 0) obj += prior[e] * Math.log(trans[e]);
    history.push(ll);
    objectiveHistory.push(obj);
    options.onIteration?.(iterations, ll);
    const converged = iterations > 0 && obj - prev <= tol * Math.abs(obj);
    if (converged || iterations >= maxIter || used === 0) {
      return {
        params: { ...init, pi: Array.from(pi), A: unflattenRows(topo, trans) },
        logLik: ll,
        history,
        objectiveHistory,
        iterations,
      };
    }
    prev = obj;
    if (prior) for (let e = 0; e < topo.nnz; e++) xi[e] += prior[e];
    trans = normaliseRows(topo, xi, minProb, maxBack, minNext);
    if (learnPi) {
      let s = 0;
      for (let j = 0; j < N; j++) s += pi[j] = Math.max(pi1[j] / used, minProb);
      for (let j = 0; j < N; j++) pi[j] /= s;
    }
    iterations++;
  }
}

export interface StreamFit extends LhmmFit {
  template: string;
  /** Every template tried: training LL and the BIC-style score used to pick one. */
  candidates: { template: string; logLik: number; score: number }[];
}

/**
 * Fits one LHMM per template on the stream's range and keeps the best by LL - (k/2) log T, with k the number
 * of free transition and start parameters (the emissions are fixed, so only the chain size is penalised).
 */
export function fitStreamLhmm(
  sequences: readonly ArrayLike<number>[],
  templates: readonly EmissionTemplate[] = DEFAULT_TEMPLATES,
  options: BaumWelchOptions & {
    screenIter?: number;
    /** MAP duration prior per template: one loop lasts cycleFrames on average (dwell cycleFrames / N per state). */
    duration?: { cycleFrames: number; strength: number };
  } = {},
): StreamFit {
  const { lo, hi } = streamRange(sequences);
  let total = 0;
  for (const s of sequences) total += s.length;
  const screenIter = Math.min(options.screenIter ?? 12, options.maxIter ?? 100);
  // Screen every template with a few Baum-Welch iterations, then run the best one to convergence.
  const candidates: StreamFit['candidates'] = [];
  let best: { fit: LhmmFit; tpl: EmissionTemplate; score: number } | null = null;
  const priorOf = (tpl: EmissionTemplate) =>
    options.duration && options.duration.strength > 0
      ? durationPrior(
          loopSuccessors(tpl.nStates),
          new Array<number>(tpl.nStates).fill(options.duration.cycleFrames / tpl.nStates),
          options.duration.strength,
        )
      : undefined;
  let bestPrior: number[][] | undefined;
  for (const tpl of templates) {
    const prior = priorOf(tpl);
    const fit = trainLhmm(lhmmFromTemplate(tpl, lo, hi), sequences, {
      ...options,
      prior,
      maxIter: screenIter,
      onIteration: undefined,
    });
    const nnz = fit.params.succ.reduce((a, r) => a + r.length, 0);
    const k = nnz - tpl.nStates + (tpl.nStates - 1);
    const score = fit.logLik - 0.5 * k * Math.log(Math.max(total, 2));
    candidates.push({ template: tpl.name, logLik: fit.logLik, score });
    if (!best || score > best.score) {
      best = { fit, tpl, score };
      bestPrior = prior;
    }
  }
  const rest = Math.max(0, (options.maxIter ?? 100) - best!.fit.iterations);
  const first = best!.fit;
  const cont =
    rest > 0 ? trainLhmm(first.params, sequences, { ...options, prior: bestPrior, maxIter: rest }) : first;
  const history = [...first.history.slice(0, -1), ...cont.history];
  const objectiveHistory = [...first.objectiveHistory.slice(0, -1), ...cont.objectiveHistory];
  return {
    ...cont,
    history,
    objectiveHistory,
    iterations: first.iterations + cont.iterations,
    template: best!.tpl.name,
    candidates,
  };
}

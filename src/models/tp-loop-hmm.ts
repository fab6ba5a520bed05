/**
 * Transition-Parameterized Loop HMM (paper section 3, eq. 1; ../shared/algorithms.md 2): the LHMM chain with
 * a_ij(t) = softmax over succ(i) of W_ij . phi_t, trained by Generalized EM. The transition into frame t
 * (from t-1) uses phi_t, the context at the arrival frame. E-step: forward-backward with those time-varying
 * rows; M-step: per source state, a few Newton steps of the weighted soft-target logistic regression
 * (softmax-regression.ts) with a ridge towards the LHMM start. pi and the fixed Gaussians stay those of the LHMM.
 */
import type { LhmmParams, TplhmmParams } from './model-types.ts';
import {
  compileTopology,
  forwardBackward,
  forwardBackwardScaled,
  scaleEmissions,
  type Topology,
} from './forward-backward.ts';
import { lhmmLogEmissions } from './loop-hmm.ts';
import { fitSoftmaxNewton, type RidgePrior, type SoftmaxData, softmaxValue } from './softmax-regression.ts';

/** W_ij = [log a_ij, 0, ..., 0]: the softmax gives back a_ij exactly (algorithms.md 2.5). */
export function tplhmmFromLhmm(lhmm: LhmmParams, featureDim: number): TplhmmParams {
  return {
    nStates: lhmm.nStates,
    succ: lhmm.succ.map((r) => r.slice()),
    means: lhmm.means.slice(),
    sds: lhmm.sds.slice(),
    pi: lhmm.pi.slice(),
    featureDim,
    W: lhmm.A.map((row) => row.map((a) => [Math.log(a), ...new Array<number>(featureDim - 1).fill(0)])),
  };
}

/** Per-frame transition rows A_t (T*nnz, stride nnz) from phi (T*D). Row 0 is filled too (unused by FB). */
export function tplhmmTransitions(
  params: TplhmmParams,
  topo: Topology,
  phi: ArrayLike<number>,
  T: number,
): Float64Array {
  const D = params.featureDim;
  const { nnz, rowStart } = topo;
  const out = new Float64Array(T * nnz);
  const Wf = new Float64Array(nnz * D);
  for (let i = 0; i < topo.nStates; i++)
    for (let k = 0; k < rowStart[i + 1] - rowStart[i]; k++)
      for (let d = 0; d < D; d++) Wf[(rowStart[i] + k) * D + d] = params.W[i][k][d];
  softmaxRowsInto(topo, () => Wf, D, phi, T, out);
  return out;
}

/**
 * a_ij(t) = softmax over succ(i) of W_ij . phi_t (paper eq. 1) into out[t*nnz + e], with the flat weights
 * weightsAt(t)[e*D + d] of frame t: one set for a TPLHMM, the active generator's for switching chains.
 */
export function softmaxRowsInto(
  topo: Topology,
  weightsAt: (t: number) => Float64Array,
  D: number,
  phi: ArrayLike<number>,
  T: number,
  out: Float64Array,
): void {
  const { nnz, rowStart } = topo;
  for (let t = 0; t < T; t++) {
    const Wf = weightsAt(t);
    const po = t * D;
    const to = t * nnz;
    for (let i = 0; i < topo.nStates; i++) {
      let m = Number.NEGATIVE_INFINITY;
      for (let e = rowStart[i]; e < rowStart[i + 1]; e++) {
        let a = 0;
        for (let d = 0; d < D; d++) a += Wf[e * D + d] * phi[po + d];
        out[to + e] = a;
        if (a > m) m = a;
      }
      let s = 0;
      for (let e = rowStart[i]; e < rowStart[i + 1]; e++) s += out[to + e] = Math.exp(out[to + e] - m);
      for (let e = rowStart[i]; e < rowStart[i + 1]; e++) out[to + e] /= s;
    }
  }
}

export interface ContextSequence {
  /** Observations of one stream (T). */
  y: ArrayLike<number>;
  /** Context vectors (T * featureDim). */
  phi: ArrayLike<number>;
}

/** Exact log-likelihood of each sequence. */
export function tplhmmSequenceLogLiks(
  params: TplhmmParams,
  sequences: readonly ContextSequence[],
): Float64Array {
  const topo = compileTopology(params.succ);
  const logB = lhmmLogEmissions(
    params,
    sequences.map((s) => s.y),
  );
  const out = new Float64Array(sequences.length);
  for (let r = 0; r < sequences.length; r++) {
    const T = sequences[r].y.length;
    if (T === 0) continue;
    const trans = tplhmmTransitions(params, topo, sequences[r].phi, T);
    out[r] = forwardBackward(topo, params.pi, logB[r], T, trans, topo.nnz).logLik;
  }
  return out;
}

export function tplhmmLogLik(params: TplhmmParams, sequences: readonly ContextSequence[]): number {
  return tplhmmSequenceLogLiks(params, sequences).reduce((a, b) => a + b, 0);
}

export interface GemOptions {
  maxIter?: number;
  tol?: number;
  /** Newton iterations per M-step (algorithms.md 2.3: 1-5). */
  newtonIter?: number;
  /**
   * Ridge on the intercepts towards the LHMM's, times the source state's occupancy (default 1). Stronger
   * than algorithms.md 2.4's 1e-2 on purpose: the LHMM is fitted under the loop bounds (loop-hmm.ts,
   * maxBack / minNext) and an unanchored softmax drifts back to running the shake backwards; anchored,
   * the average-context transitions stay near the LHMM's and the slopes carry the audio's influence.
   */
  lambdaBias?: number;
  /** Ridge on the slopes (algorithms.md 2.4: ~1). */
  lambdaSlope?: number;
  /**
   * Newton runs on the examples with gamma_{t-1}(i) >= pruneWeight only (gamma is peaked, so this keeps
   * few frames per state); the step is then accepted only if the EXACT Q_i over all examples (weights
   * above 1e-12) did not decrease, so the GEM guarantee holds. Default 1e-3.
   */
  pruneWeight?: number;
  /** Centre of the ridge (default `init`): e.g. the LHMM start when `init` is a warm start on a ridge path. */
  priorCenter?: TplhmmParams;
  onIteration?: (iteration: number, logLik: number, objective: number) => void;
}

export interface GemFit {
  params: TplhmmParams;
  logLik: number;
  /** LL of the parameters at each E-step; history[0] is the start (the LHMM's LL when initialised from it). */
  history: number[];
  /** Penalised objective LL - ridge at each E-step (never decreases). */
  objectiveHistory: number[];
  iterations: number;
  /** The ridge strengths used, ridge[i][k][d] (the shape of W): lambdaBias x occupancy, lambdaSlope. */
  ridge: number[][][];
}

function ridgePenalty(params: TplhmmParams, priors: RidgePrior[]): number {
  let pen = 0;
  for (let i = 0; i < params.nStates; i++) {
    const K = params.succ[i].length;
    const D = params.featureDim;
    for (let k = 0; k < K; k++)
      for (let d = 0; d < D; d++) {
        const diff = params.W[i][k][d] - priors[i].center[k * D + d];
        pen += 0.5 * priors[i].lambda[k * D + d] * diff * diff;
      }
  }
  return pen;
}

/** GEM for a TPLHMM (algorithms.md 2.2-2.5). The prior centre is `init` (the LHMM), so LL never falls below its start. */
export function trainTplhmm(
  init: TplhmmParams,
  sequences: readonly ContextSequence[],
  options: GemOptions = {},
): GemFit {
  const maxIter = options.maxIter ?? 30;
  const tol = options.tol ?? 1e-6;
  const newtonIter = options.newtonIter ?? 3;
  const lambdaBias = options.lambdaBias ?? 1;
  const lambdaSlope = options.lambdaSlope ?? 1;
  const pruneWeight = options.pruneWeight ?? 1e-3;
  const minWeight = 1e-12;
  const topo = compileTopology(init.succ);
  const N = topo.nStates;
  const D = init.featureDim;
  const { nnz, rowStart } = topo;
  const scaled = lhmmLogEmissions(
    init,
    sequences.map((s) => s.y),
  ).map((lb, r) => scaleEmissions(lb, sequences[r].y.length, N));
  const params: TplhmmParams = { ...init, W: init.W.map((r) => r.map((w) => w.slice())) };
  let priors: RidgePrior[] | null = null;
  const history: number[] = [];
  const objectiveHistory: number[] = [];
  let iterations = 0;
  let prevObj = Number.NEGATIVE_INFINITY;
  for (;;) {
    // E-step: posterior transition counts per frame, gathered into per-state regression examples.
    const feats: number[][] = Array.from({ length: N }, () => []);
    const targs: number[][] = Array.from({ length: N }, () => []);
    const wts: number[][] = Array.from({ length: N }, () => []);
    let ll = 0;
    for (let r = 0; r < sequences.length; r++) {
      const T = sequences[r].y.length;
      if (T === 0) continue;
      const phi = sequences[r].phi;
      const trans = tplhmmTransitions(params, topo, phi, T);
      const xiFrames = new Float64Array(T * nnz);
      const fb = forwardBackwardScaled(topo, params.pi, scaled[r], T, trans, nnz, { xiFrames });
      if (!Number.isFinite(fb.logLik)) continue;
      ll += fb.logLik;
      for (let t = 1; t < T; t++) {
        for (let i = 0; i < N; i++) {
          const g = fb.gamma[(t - 1) * N + i];
          if (g < minWeight) continue;
          wts[i].push(g);
          for (let e = rowStart[i]; e < rowStart[i + 1]; e++) targs[i].push(xiFrames[t * nnz + e] / g);
          for (let d = 0; d < D; d++) feats[i].push(phi[t * D + d]);
        }
      }
    }
    if (!priors) {
      priors = [];
      for (let i = 0; i < N; i++) {
        const K = rowStart[i + 1] - rowStart[i];
        let occ = 0;
        for (const g of wts[i]) occ += g;
        const lb = lambdaBias * Math.max(occ, 1);
        const center = new Float64Array(K * D);
        const lambda = new Float64Array(K * D);
        for (let k = 0; k < K; k++)
          for (let d = 0; d < D; d++) {
            center[k * D + d] = (options.priorCenter ?? init).W[i][k][d];
            lambda[k * D + d] = d === 0 ? lb : lambdaSlope;
          }
        priors.push({ center, lambda });
      }
    }
    const obj = ll - ridgePenalty(params, priors);
    history.push(ll);
    objectiveHistory.push(obj);
    options.onIteration?.(iterations, ll, obj);
    const converged = iterations > 0 && obj - prevObj <= tol * Math.abs(obj);
    if (converged || iterations >= maxIter) {
      const ridge = params.W.map((row, i) =>
        row.map((_w, k) => Array.from(priors![i].lambda.subarray(k * D, (k + 1) * D))),
      );
      return { params, logLik: ll, history, objectiveHistory, iterations, ridge };
    }
    prevObj = obj;
    // M-step: each source state's regression, warm-started at the current W_i.
    for (let i = 0; i < N; i++) {
      const K = rowStart[i + 1] - rowStart[i];
      if (K < 2 || wts[i].length === 0) continue;
      const data: SoftmaxData = {
        nClasses: K,
        dim: D,
        nExamples: wts[i].length,
        features: Float64Array.from(feats[i]),
        targets: Float64Array.from(targs[i]),
        weights: Float64Array.from(wts[i]),
      };
      const W0 = new Float64Array(K * D);
      for (let k = 0; k < K; k++) for (let d = 0; d < D; d++) W0[k * D + d] = params.W[i][k][d];
      const W = gemStateStep(data, priors[i], W0, newtonIter, pruneWeight);
      if (W) for (let k = 0; k < K; k++) for (let d = 0; d < D; d++) params.W[i][k][d] = W[k * D + d];
    }
    iterations++;
  }
}

/**
 * One GEM M-step of a source state's regression (algorithms.md 2.3): a few Newton steps on the examples with
 * weight >= pruneWeight, accepted only if the EXACT Q_i over all examples did not decrease; null = keep W0.
 */
export function gemStateStep(
  data: SoftmaxData,
  prior: RidgePrior,
  W0: Float64Array,
  newtonIter: number,
  pruneWeight: number,
): Float64Array | null {
  const pruned = pruneExamples(data, pruneWeight);
  const fit = fitSoftmaxNewton(pruned, prior, W0, { maxIter: newtonIter });
  if (pruned !== data)
    return softmaxValue(data, prior, fit.W) >= softmaxValue(data, prior, W0) ? fit.W : null;
  return fit.value >= fit.startValue ? fit.W : null;
}

/** The examples with weight >= minWeight (the same object when none is dropped). */
export function pruneExamples(data: SoftmaxData, minWeight: number): SoftmaxData {
  const { nClasses: K, dim: D, nExamples: M } = data;
  let keep = 0;
  for (let m = 0; m < M; m++) if (data.weights[m] >= minWeight) keep++;
  if (keep === M) return data;
  const features = new Float64Array(keep * D);
  const targets = new Float64Array(keep * K);
  const weights = new Float64Array(keep);
  let o = 0;
  for (let m = 0; m < M; m++) {
    if (!(data.weights[m] >= minWeight)) continue;
    features.set(data.features.subarray(m * D, (m + 1) * D), o * D);
    targets.set(data.targets.subarray(m * K, (m + 1) * K), o * K);
    weights[o++] = data.weights[m];
  }
  return { nClasses: K, dim: D, nExamples: keep, features, targets, weights };
}

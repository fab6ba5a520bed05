/**
 * Weighted soft-target multinomial logistic regression with a ridge towards a prior centre, fitted by
 * Newton's method with Armijo backtracking (../shared/algorithms.md 2.3). It is the TPLHMM M-step for one
 * source state (K = |succ(i)| classes, examples = frames with their gamma_{t-1}(i) weight and xi/gamma
 * soft targets) and is generic enough for the coupled model's M-step (any K, any feature vectors).
 *
 * Objective (to be maximised), W is K x D row-major (W[j*D + d]):
 *   Q(W) = sum_m w_m sum_j q_mj log p_mj(W) - 1/2 sum_{j,d} lambda_jd (W_jd - W0_jd)^2,
 *   p_mj = exp(W_j . x_m) / sum_k exp(W_k . x_m).
 * Gradient:  dQ/dW_jd = sum_m w_m (q_mj - p_mj) x_md - lambda_jd (W_jd - W0_jd).
 * Hessian:   -sum_m w_m p_mj (delta_jk - p_mk) x_md x_me - lambda_jd delta_(jd),(ke)   (negative definite if lambda > 0).
 */
import { softmaxSumsKernel, softmaxValueKernel } from './wasm-train/band-kernels.ts';

export interface SoftmaxData {
  /** K */
  nClasses: number;
  /** D */
  dim: number;
  /** M */
  nExamples: number;
  /** M x D row-major feature vectors. */
  features: Float64Array;
  /** M x K row-major soft targets q_m (each row a distribution; rows need not be exactly normalised). */
  targets: Float64Array;
  /** M example weights w_m >= 0. */
  weights: Float64Array;
}

export interface RidgePrior {
  /** K x D prior centre W0. */
  center: Float64Array;
  /** K x D ridge strengths lambda (>= 0). */
  lambda: Float64Array;
}

export interface SoftmaxEvaluation {
  value: number;
  grad: Float64Array;
  /** (K*D) x (K*D) row-major Hessian, present when requested. */
  hess?: Float64Array;
}

/** Log-softmax of logits[0..K-1] into out; returns log-sum-exp. */
export function logSoftmax(logits: ArrayLike<number>, K: number, out: Float64Array): number {
  let m = Number.NEGATIVE_INFINITY;
  for (let k = 0; k < K; k++) if (logits[k] > m) m = logits[k];
  let s = 0;
  for (let k = 0; k < K; k++) s += Math.exp(logits[k] - m);
  const lse = m + Math.log(s);
  for (let k = 0; k < K; k++) out[k] = logits[k] - lse;
  return lse;
}

/** Q(W), its gradient and optionally its Hessian. */
export function softmaxObjective(
  data: SoftmaxData,
  prior: RidgePrior,
  W: Float64Array,
  withHessian = false,
): SoftmaxEvaluation {
  const { nClasses: K, dim: D, nExamples: M, features, targets, weights } = data;
  const P = K * D;
  const grad = new Float64Array(P);
  const p = new Float64Array(K);
  // Hessian accumulated as sum_m c_jk(m) * x_m x_m^T for j <= k and d <= e only, unpacked at the end.
  const nPair = (K * (K + 1)) / 2;
  const nOuter = (D * (D + 1)) / 2;
  const acc = withHessian ? new Float64Array(nPair * nOuter) : null;
  const outer = new Float64Array(nOuter);
  const cjk = new Float64Array(nPair);
  // The example sums in the training kernel (the same bits), else below.
  const summed = softmaxSumsKernel(data, W, grad, acc);
  let value = summed ?? 0;
  for (let m = 0; summed === null && m < M; m++) {
    const wm = weights[m];
    if (!(wm > 0)) continue;
    const xo = m * D;
    const qo = m * K;
    let mx = Number.NEGATIVE_INFINITY;
    for (let j = 0; j < K; j++) {
      let a = 0;
      for (let d = 0; d < D; d++) a += W[j * D + d] * features[xo + d];
      p[j] = a;
      if (a > mx) mx = a;
    }
    let z = 0;
    for (let j = 0; j < K; j++) z += Math.exp(p[j] - mx);
    const lse = mx + Math.log(z);
    let qs = 0;
    for (let j = 0; j < K; j++) {
      const q = targets[qo + j];
      qs += q;
      if (q !== 0) value += wm * q * (p[j] - lse);
      p[j] = Math.exp(p[j] - lse);
    }
    for (let j = 0; j < K; j++) {
      // With un-normalised targets the gradient is w (q_j - qs p_j).
      const r = wm * (targets[qo + j] - qs * p[j]);
      if (r !== 0) for (let d = 0; d < D; d++) grad[j * D + d] += r * features[xo + d];
    }
    if (acc) {
      let o = 0;
      for (let d = 0; d < D; d++) {
        const xd = features[xo + d];
        for (let e = d; e < D; e++) outer[o++] = xd * features[xo + e];
      }
      const wq = wm * qs;
      let q = 0;
      for (let j = 0; j < K; j++)
        for (let k = j; k < K; k++) cjk[q++] = wq * p[j] * ((j === k ? 1 : 0) - p[k]);
      for (let pr = 0; pr < nPair; pr++) {
        const c = cjk[pr];
        if (c === 0) continue;
        const base = pr * nOuter;
        for (let o2 = 0; o2 < nOuter; o2++) acc[base + o2] += c * outer[o2];
      }
    }
  }
  let hess: Float64Array | undefined;
  if (acc) {
    hess = new Float64Array(P * P);
    let pr = 0;
    for (let j = 0; j < K; j++)
      for (let k = j; k < K; k++, pr++) {
        let o = 0;
        for (let d = 0; d < D; d++)
          for (let e = d; e < D; e++, o++) {
            const v = -acc[pr * nOuter + o];
            hess[(j * D + d) * P + k * D + e] = v;
            hess[(j * D + e) * P + k * D + d] = v;
            hess[(k * D + d) * P + j * D + e] = v;
            hess[(k * D + e) * P + j * D + d] = v;
          }
      }
  }
  for (let a = 0; a < P; a++) {
    const diff = W[a] - prior.center[a];
    value -= 0.5 * prior.lambda[a] * diff * diff;
    grad[a] -= prior.lambda[a] * diff;
    if (hess) hess[a * P + a] -= prior.lambda[a];
  }
  return hess ? { value, grad, hess } : { value, grad };
}

/** Q(W) alone: softmaxObjective(...).value by the same arithmetic, without the gradient's work. */
export function softmaxValue(data: SoftmaxData, prior: RidgePrior, W: Float64Array): number {
  const { nClasses: K, dim: D, nExamples: M, features, targets, weights } = data;
  const P = K * D;
  const p = new Float64Array(K);
  const summed = softmaxValueKernel(data, W);
  let value = summed ?? 0;
  for (let m = 0; summed === null && m < M; m++) {
    const wm = weights[m];
    if (!(wm > 0)) continue;
    const xo = m * D;
    const qo = m * K;
    let mx = Number.NEGATIVE_INFINITY;
    for (let j = 0; j < K; j++) {
      let a = 0;
      for (let d = 0; d < D; d++) a += W[j * D + d] * features[xo + d];
      p[j] = a;
      if (a > mx) mx = a;
    }
    let z = 0;
    for (let j = 0; j < K; j++) z += Math.exp(p[j] - mx);
    const lse = mx + Math.log(z);
    for (let j = 0; j < K; j++) {
      const q = targets[qo + j];
      if (q !== 0) value += wm * q * (p[j] - lse);
    }
  }
  for (let a = 0; a < P; a++) {
    const diff = W[a] - prior.center[a];
    value -= 0.5 * prior.lambda[a] * diff * diff;
  }
  return value;
}

/**
 * Solves A x = b for a symmetric positive definite A (n x n, row-major) by Cholesky.
 * Returns null when A is not numerically positive definite. A and b are not modified.
 */
export function choleskySolve(A: ArrayLike<number>, b: ArrayLike<number>, n: number): Float64Array | null {
  const L = new Float64Array(n * n);
  for (let i = 0; i < n; i++) {
    for (let j = 0; j <= i; j++) {
      let s = A[i * n + j];
      for (let k = 0; k < j; k++) s -= L[i * n + k] * L[j * n + k];
      if (i === j) {
        if (!(s > 0)) return null;
        L[i * n + i] = Math.sqrt(s);
      } else {
        L[i * n + j] = s / L[j * n + j];
      }
    }
  }
  const x = new Float64Array(n);
  for (let i = 0; i < n; i++) {
    let s = b[i];
    for (let k = 0; k < i; k++) s -= L[i * n + k] * x[k];
    x[i] = s / L[i * n + i];
  }
  for (let i = n - 1; i >= 0; i--) {
    let s = x[i];
    for (let k = i + 1; k < n; k++) s -= L[k * n + i] * x[k];
    x[i] = s / L[i * n + i];
  }
  return x;
}

export interface NewtonOptions {
  /** Newton iterations (algorithms.md 2.3 suggests 1-5 per M-step). */
  maxIter?: number;
  /** Stop when ||grad|| < gradTol * (1 + sum of weights). */
  gradTol?: number;
  /** Armijo sufficient-increase constant. */
  armijo?: number;
  maxHalvings?: number;
}

export interface NewtonResult {
  W: Float64Array;
  value: number;
  startValue: number;
  iterations: number;
  gradNorm: number;
  converged: boolean;
}

/**
 * Maximises Q from W (not modified). Each step solves (-H) delta = grad (Cholesky, with diagonal jitter
 * if -H is singular, e.g. lambda = 0), then halves the step until Q(W + s delta) >= Q(W) + c s grad.delta.
 * The returned value is never below the start value.
 */
export function fitSoftmaxNewton(
  data: SoftmaxData,
  prior: RidgePrior,
  W: Float64Array,
  options: NewtonOptions = {},
): NewtonResult {
  const maxIter = options.maxIter ?? 5;
  const gradTol = options.gradTol ?? 1e-6;
  const c1 = options.armijo ?? 1e-4;
  const maxHalvings = options.maxHalvings ?? 40;
  const P = data.nClasses * data.dim;
  let totalW = 0;
  for (let m = 0; m < data.nExamples; m++) totalW += Math.max(data.weights[m], 0);
  let cur: Float64Array = Float64Array.from(W);
  let ev = softmaxObjective(data, prior, cur, false);
  const startValue = ev.value;
  let gradNorm = norm(ev.grad);
  let iterations = 0;
  let converged = gradNorm < gradTol * (1 + totalW);
  while (!converged && iterations < maxIter) {
    iterations++;
    // The Hessian is only needed where a step starts; line-search trials compute value and gradient.
    const H = softmaxObjective(data, prior, cur, true).hess!;
    const negH = new Float64Array(P * P);
    for (let a = 0; a < P * P; a++) negH[a] = -H[a];
    let step: Float64Array | null = choleskySolve(negH, ev.grad, P);
    let jitter = 1e-10 * (1 + totalW);
    while (step === null && jitter < 1e12) {
      for (let a = 0; a < P; a++) negH[a * P + a] = -H[a * P + a] + jitter;
      step = choleskySolve(negH, ev.grad, P);
      jitter *= 100;
    }
    if (step === null) break;
    let slope = 0;
    for (let a = 0; a < P; a++) slope += ev.grad[a] * step[a];
    if (!(slope > 0)) break;
    let s = 1;
    let accepted: { W: Float64Array; ev: SoftmaxEvaluation } | null = null;
    for (let h = 0; h <= maxHalvings; h++) {
      const trial = new Float64Array(P);
      for (let a = 0; a < P; a++) trial[a] = cur[a] + s * step[a];
      const tv = softmaxObjective(data, prior, trial, false);
      if (Number.isFinite(tv.value) && tv.value >= ev.value + c1 * s * slope) {
        accepted = { W: trial, ev: tv };
        break;
      }
      s *= 0.5;
    }
    if (!accepted) break;
    cur = accepted.W;
    ev = accepted.ev;
    gradNorm = norm(ev.grad);
    converged = gradNorm < gradTol * (1 + totalW);
  }
  return { W: cur, value: ev.value, startValue, iterations, gradNorm, converged };
}

function norm(v: Float64Array): number {
  let s = 0;
  for (let a = 0; a < v.length; a++) s += v[a] * v[a];
  return Math.sqrt(s);
}

/**
 * The band fits' kernels: switching-chains.ts groupEmissions, lhmmTrans and eStepRows' sums,
 * tp-loop-hmm.ts softmaxRowsInto, forward-backward.ts forwardBackwardScaled and softmax-regression.ts's
 * example sums.
 */
import { f64At, i32At, setF64 } from './access';
import { expShifted, fdExp, fdLog } from '../../../core/wasm/assembly/fdlibm';
export function lhmmTrans(nnz: i32, rows: usize, group: usize, T: i32, out: usize): void {
  const bytes: usize = <usize>nnz << 3;
  for (let t: i32 = 0; t < T; t++) memory.copy(out + <usize>t * bytes, rows + <usize>i32At(group, t) * bytes, bytes);
}

/** tp-loop-hmm.ts softmaxRowsInto with the weights of frame t's group (Wf: nnz * D doubles per group). */
export function softmaxTrans(
  N: i32,
  nnz: i32,
  rowStart: usize,
  Wf: usize,
  D: i32,
  phi: usize,
  group: usize,
  T: i32,
  out: usize,
): void {
  for (let t: i32 = 0; t < T; t++) {
    const W: usize = Wf + (<usize>(i32At(group, t) * nnz * D) << 3);
    const po = t * D;
    const to = t * nnz;
    for (let i: i32 = 0; i < N; i++) {
      const e0 = i32At(rowStart, i);
      const e1 = i32At(rowStart, i + 1);
      let m = -Infinity;
      for (let e = e0; e < e1; e++) {
        let a = 0.0;
        for (let d: i32 = 0; d < D; d++) a += f64At(W, e * D + d) * f64At(phi, po + d);
        setF64(out, to + e, a);
        if (a > m) m = a;
      }
      let s = 0.0;
      for (let e = e0; e < e1; e++) {
        const v = expShifted(f64At(out, to + e) - m);
        setF64(out, to + e, v);
        s += v;
      }
      for (let e = e0; e < e1; e++) setF64(out, to + e, f64At(out, to + e) / s);
    }
  }
}

/**
 * forward-backward.ts forwardBackwardScaled with xiFrames (row t the moves t-1 -> t, row 0 zero) on
 * finite scaled emissions; topo at `tp`: 5 addresses [rowStart, source, target, predStart, predEdge].
 * Returns the log-likelihood (-Infinity: no path; gamma and xi are then not written).
 */
export function forwardBackward(
  N: i32,
  nnz: i32,
  tp: usize,
  pi: usize,
  emis: usize,
  logMax: usize,
  T: i32,
  trans: usize,
  alpha: usize,
  scale: usize,
  gamma: usize,
  xi: usize,
  beta: usize,
  nextBeta: usize,
  w: usize,
): f64 {
  const rowStart: usize = load<i32>(tp);
  const source: usize = load<i32>(tp, 4);
  const target: usize = load<i32>(tp, 8);
  const predStart: usize = load<i32>(tp, 12);
  const predEdge: usize = load<i32>(tp, 16);
  let logLik = 0.0;
  for (let t: i32 = 0; t < T; t++) {
    const row = t * N;
    if (t == 0) {
      for (let j: i32 = 0; j < N; j++) setF64(alpha, j, f64At(pi, j) * f64At(emis, j));
    } else {
      const prev = row - N;
      const tb = t * nnz;
      for (let j: i32 = 0; j < N; j++) {
        let a = 0.0;
        const q1 = i32At(predStart, j + 1);
        for (let q = i32At(predStart, j); q < q1; q++) {
          const e = i32At(predEdge, q);
          a += f64At(alpha, prev + i32At(source, e)) * f64At(trans, tb + e);
        }
        setF64(alpha, row + j, a * f64At(emis, row + j));
      }
    }
    let c = 0.0;
    for (let j: i32 = 0; j < N; j++) c += f64At(alpha, row + j);
    if (!(c > 0)) return -Infinity;
    setF64(scale, t, c);
    const inv = 1 / c;
    for (let j: i32 = 0; j < N; j++) setF64(alpha, row + j, f64At(alpha, row + j) * inv);
    logLik += fdLog(c) + f64At(logMax, t);
  }
  for (let j: i32 = 0; j < N; j++) setF64(beta, j, 1);
  for (let e: i32 = 0; e < nnz; e++) setF64(xi, e, 0);
  for (let t = T - 1; t >= 0; t--) {
    const row = t * N;
    let gs = 0.0;
    for (let j: i32 = 0; j < N; j++) {
      const g = f64At(alpha, row + j) * f64At(beta, j);
      setF64(gamma, row + j, g);
      gs += g;
    }
    const ig = 1 / gs;
    for (let j: i32 = 0; j < N; j++) setF64(gamma, row + j, f64At(gamma, row + j) * ig);
    if (t == 0) break;
    const prev = row - N;
    const tb = t * nnz;
    const ic = 1 / f64At(scale, t);
    for (let j: i32 = 0; j < N; j++) setF64(w, j, f64At(emis, row + j) * f64At(beta, j) * ic);
    for (let i: i32 = 0; i < N; i++) {
      let b = 0.0;
      const ai = f64At(alpha, prev + i);
      const e1 = i32At(rowStart, i + 1);
      for (let e = i32At(rowStart, i); e < e1; e++) {
        const v = f64At(trans, tb + e) * f64At(w, i32At(target, e));
        b += v;
        setF64(xi, tb + e, ai * v);
      }
      setF64(nextBeta, i, b);
    }
    memory.copy(beta, nextBeta, <usize>N << 3);
  }
  return logLik;
}

/**
 * softmax-regression.ts softmaxObjective's example sums (before the ridge terms): returns the value, adds
 * the gradient into grad (K*D) and, when acc != 0, the Hessian's packed pair x outer sums into acc
 * (K(K+1)/2 x D(D+1)/2). p (K), outer (D(D+1)/2) and cjk (K(K+1)/2) are scratch; each example's
 * probabilities go to probs (M x K), for softmaxHess at the same weights.
 */
export function softmaxSums(
  K: i32,
  D: i32,
  M: i32,
  features: usize,
  targets: usize,
  weights: usize,
  W: usize,
  grad: usize,
  acc: usize,
  p: usize,
  outer: usize,
  cjk: usize,
  probs: usize,
): f64 {
  const nPair = (K * (K + 1)) / 2;
  const nOuter = (D * (D + 1)) / 2;
  let value = 0.0;
  for (let m: i32 = 0; m < M; m++) {
    const wm = f64At(weights, m);
    if (!(wm > 0)) continue;
    const xo = m * D;
    const qo = m * K;
    let mx = -Infinity;
    for (let j: i32 = 0; j < K; j++) {
      let a = 0.0;
      for (let d: i32 = 0; d < D; d++) a += f64At(W, j * D + d) * f64At(features, xo + d);
      setF64(p, j, a);
      if (a > mx) mx = a;
    }
    let z = 0.0;
    for (let j: i32 = 0; j < K; j++) z += expShifted(f64At(p, j) - mx);
    const lse = mx + fdLog(z);
    let qs = 0.0;
    for (let j: i32 = 0; j < K; j++) {
      const q = f64At(targets, qo + j);
      qs += q;
      if (q != 0) value += wm * q * (f64At(p, j) - lse);
      setF64(p, j, fdExp(f64At(p, j) - lse));
    }
    for (let j: i32 = 0; j < K; j++) {
      const r = wm * (f64At(targets, qo + j) - qs * f64At(p, j));
      if (r != 0) for (let d: i32 = 0; d < D; d++) setF64(grad, j * D + d, f64At(grad, j * D + d) + r * f64At(features, xo + d));
    }
    for (let j: i32 = 0; j < K; j++) setF64(probs, qo + j, f64At(p, j));
    if (acc) {
      let o: i32 = 0;
      for (let d: i32 = 0; d < D; d++) {
        const xd = f64At(features, xo + d);
        for (let e = d; e < D; e++) setF64(outer, o++, xd * f64At(features, xo + e));
      }
      const wq = wm * qs;
      let q: i32 = 0;
      for (let j: i32 = 0; j < K; j++)
        for (let k = j; k < K; k++) setF64(cjk, q++, wq * f64At(p, j) * ((j == k ? 1.0 : 0.0) - f64At(p, k)));
      for (let pr: i32 = 0; pr < nPair; pr++) {
        const c = f64At(cjk, pr);
        if (c == 0) continue;
        const base = pr * nOuter;
        for (let o2: i32 = 0; o2 < nOuter; o2++) setF64(acc, base + o2, f64At(acc, base + o2) + c * f64At(outer, o2));
      }
    }
  }
  return value;
}

/** softmax-regression.ts softmaxValue's example sums (before the ridge terms). */
export function softmaxValueSum(K: i32, D: i32, M: i32, features: usize, targets: usize, weights: usize, W: usize, p: usize): f64 {
  let value = 0.0;
  for (let m: i32 = 0; m < M; m++) {
    const wm = f64At(weights, m);
    if (!(wm > 0)) continue;
    const xo = m * D;
    const qo = m * K;
    let mx = -Infinity;
    for (let j: i32 = 0; j < K; j++) {
      let a = 0.0;
      for (let d: i32 = 0; d < D; d++) a += f64At(W, j * D + d) * f64At(features, xo + d);
      setF64(p, j, a);
      if (a > mx) mx = a;
    }
    let z = 0.0;
    for (let j: i32 = 0; j < K; j++) z += expShifted(f64At(p, j) - mx);
    const lse = mx + fdLog(z);
    for (let j: i32 = 0; j < K; j++) {
      const q = f64At(targets, qo + j);
      if (q != 0) value += wm * q * (f64At(p, j) - lse);
    }
  }
  return value;
}

/**
 * softmaxSums's Hessian part alone from the probabilities it left in probs (the same weights, so the same
 * numbers without recomputing the softmax).
 */
export function softmaxHess(
  K: i32,
  D: i32,
  M: i32,
  features: usize,
  targets: usize,
  weights: usize,
  probs: usize,
  acc: usize,
  outer: usize,
  cjk: usize,
): void {
  const nPair = (K * (K + 1)) / 2;
  const nOuter = (D * (D + 1)) / 2;
  for (let m: i32 = 0; m < M; m++) {
    const wm = f64At(weights, m);
    if (!(wm > 0)) continue;
    const xo = m * D;
    const qo = m * K;
    let qs = 0.0;
    for (let j: i32 = 0; j < K; j++) qs += f64At(targets, qo + j);
    let o: i32 = 0;
    for (let d: i32 = 0; d < D; d++) {
      const xd = f64At(features, xo + d);
      for (let e = d; e < D; e++) setF64(outer, o++, xd * f64At(features, xo + e));
    }
    const wq = wm * qs;
    let q: i32 = 0;
    for (let j: i32 = 0; j < K; j++)
      for (let k = j; k < K; k++)
        setF64(cjk, q++, wq * f64At(probs, qo + j) * ((j == k ? 1.0 : 0.0) - f64At(probs, qo + k)));
    for (let pr: i32 = 0; pr < nPair; pr++) {
      const c = f64At(cjk, pr);
      if (c == 0) continue;
      const base = pr * nOuter;
      for (let o2: i32 = 0; o2 < nOuter; o2++) setF64(acc, base + o2, f64At(acc, base + o2) + c * f64At(outer, o2));
    }
  }
}

/**
 * switching-chains.ts eStepRows' sums of one sequence after its forward-backward: the gain statistics
 * (addGainStats: A, B, n per group) and each group's edge counts (counts: nnz doubles per group).
 */
export function lhmmStats(
  N: i32,
  nnz: i32,
  T: i32,
  group: usize,
  gamma: usize,
  xi: usize,
  y: usize,
  inv2: usize,
  means: usize,
  counts: usize,
  A: usize,
  B: usize,
  n: usize,
): void {
  for (let t: i32 = 0; t < T; t++) {
    const g = i32At(group, t);
    const yt = f64At(y, t);
    let a = 0.0;
    let b = 0.0;
    for (let i: i32 = 0; i < N; i++) {
      const w = f64At(gamma, t * N + i) * f64At(inv2, i);
      a += w;
      b += w * f64At(means, i);
    }
    setF64(A, g, f64At(A, g) + a * yt * yt);
    setF64(B, g, f64At(B, g) + b * yt);
    setF64(n, g, f64At(n, g) + 1);
  }
  for (let t: i32 = 1; t < T; t++) {
    const c: usize = counts + (<usize>(i32At(group, t) * nnz) << 3);
    const o = t * nnz;
    for (let e: i32 = 0; e < nnz; e++) setF64(c, e, f64At(c, e) + f64At(xi, o + e));
  }
}

/**
 * switching-chains.ts groupEmissions for one sequence: frame t's scaled emissions from the Gaussians of its
 * group (mu, inv = 1/sd, logSd = log sd + log sqrt(2 pi): N per group) into emis (T x N) and logMax (T),
 * lb (N) scratch. Returns 0 when some frame has no finite log-emission (the JS `finite` false).
 */
export function groupEmissions(
  N: i32,
  mu: usize,
  inv: usize,
  logSd: usize,
  y: usize,
  group: usize,
  T: i32,
  lb: usize,
  emis: usize,
  logMax: usize,
): i32 {
  let finite: i32 = 1;
  for (let t: i32 = 0; t < T; t++) {
    const o = i32At(group, t) * N;
    const yt = f64At(y, t);
    let m = -Infinity;
    for (let j: i32 = 0; j < N; j++) {
      const z = (yt - f64At(mu, o + j)) * f64At(inv, o + j);
      const v = -0.5 * z * z - f64At(logSd, o + j);
      setF64(lb, j, v);
      if (v > m) m = v;
    }
    if (!isFinite<f64>(m)) {
      finite = 0;
      m = 0;
    }
    setF64(logMax, t, m);
    const row = t * N;
    for (let j: i32 = 0; j < N; j++) setF64(emis, row + j, Math.max(expShifted(f64At(lb, j) - m), 1e-300));
  }
  return finite;
}

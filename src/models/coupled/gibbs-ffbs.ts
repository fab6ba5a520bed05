/**
 * Blocked Gibbs sampling for the CTPLHMM by forward-filtering backward-sampling one whole stream at a
 * time (algorithms.md 3.2 (a)). With every other chain fixed, chain c is an HMM with
 *  - transition A^c_t(i, j) = softmax over j in succ_c(i) of W_c . phi_t + sum_{d!=c} U[c][d][s^d_{t-1}][j];
 *  - local evidence E^c_t(j) = b^c_j(y^c_t) * prod_{d!=c} P(s^d_{t+1} | s^d_t, s^c_t = j, s^{-(c,d)}_t),
 *    where each child's factor keeps its normaliser Z^d, which depends on j.
 * The draw of s^c_{1:T} from that conditional is exact, so the sampler is valid for any coupling strength.
 */
import type { Rng } from '../../core/prng.ts';
import { sampleBackward } from '../forward-backward.ts';
import type { CoupledStructure, SequenceFrames } from './structure.ts';

export interface FfbsWorkspace {
  alpha: Float64Array;
  A: Float64Array;
  E: Float64Array;
  scale: Float64Array;
  ebeta: Float64Array;
  eR: Float64Array;
  tk: Int32Array;
  num: Float64Array;
  den: Float64Array;
  beta: Float64Array;
}

export function makeWorkspace(m: CoupledStructure, T: number): FfbsWorkspace {
  let maxN = 0;
  let maxNnz = 0;
  let maxDeg = 0;
  for (const ch of m.chains) {
    maxN = Math.max(maxN, ch.N);
    maxNnz = Math.max(maxNnz, ch.nnz);
    maxDeg = Math.max(maxDeg, ch.maxDeg);
  }
  return {
    alpha: new Float64Array(T * maxN),
    A: new Float64Array(T * maxNnz),
    E: new Float64Array(T * maxN),
    scale: new Float64Array(T),
    ebeta: new Float64Array(maxN),
    eR: new Float64Array(maxDeg),
    tk: new Int32Array(maxDeg),
    num: new Float64Array(maxN),
    den: new Float64Array(maxN),
    beta: new Float64Array(2 * maxN),
  };
}

/**
 * Fill ws.A with chain c's transition probabilities into every frame t >= 1 given the other chains'
 * current paths, ws.E with its local evidence; return nothing. `coupled` false drops every U term
 * (the chain's own TPLHMM posterior: the initial FFBS of algorithms.md 3.3 step 2).
 */
function conditionalChain(
  m: CoupledStructure,
  seq: SequenceFrames,
  states: Int16Array[],
  c: number,
  ws: FfbsWorkspace,
  coupled: boolean,
): void {
  const { T } = seq;
  const C = m.C;
  const ch = m.chains[c];
  const { N, nnz, off, tgt } = ch;
  const { eB, eW } = seq.frames[c];
  const { A, E, ebeta, eR, num, den } = ws;
  // Hoisted per-parent and per-child views, so the frame loop touches typed arrays only.
  const parTab: Float64Array[] = [];
  const parStates: Int16Array[] = [];
  const kids: {
    Nd: number;
    off: Int32Array;
    tgt: Int32Array;
    nnz: number;
    eW: Float64Array;
    euc: Float64Array;
    s: Int16Array;
    otherTab: Float64Array[];
    otherStates: Int16Array[];
  }[] = [];
  if (coupled)
    for (let d = 0; d < C; d++) {
      if (d === c) continue;
      parTab.push(m.eU[c][d]!);
      parStates.push(states[d]);
      const chd = m.chains[d];
      const otherTab: Float64Array[] = [];
      const otherStates: Int16Array[] = [];
      for (let g = 0; g < C; g++)
        if (g !== d && g !== c) {
          otherTab.push(m.eU[d][g]!);
          otherStates.push(states[g]);
        }
      kids.push({
        Nd: chd.N,
        off: chd.off,
        tgt: chd.tgt,
        nnz: chd.nnz,
        eW: seq.frames[d].eW,
        euc: m.eU[d][c]!,
        s: states[d],
        otherTab,
        otherStates,
      });
    }
  const nPar = parTab.length;
  const tk = ws.tk;
  for (let t = 0; t < T; t++) {
    // Own transition into t.
    if (t > 0) {
      for (let j = 0; j < N; j++) ebeta[j] = 1;
      for (let q = 0; q < nPar; q++) {
        const eu = parTab[q];
        const base = parStates[q][t - 1] * N;
        for (let j = 0; j < N; j++) ebeta[j] *= eu[base + j];
      }
      const rowT = t * nnz;
      for (let i = 0; i < N; i++) {
        let s = 0;
        for (let e = off[i]; e < off[i + 1]; e++) {
          const v = eW[rowT + e] * ebeta[tgt[e]];
          A[rowT + e] = v;
          s += v;
        }
        const inv = 1 / s;
        for (let e = off[i]; e < off[i + 1]; e++) A[rowT + e] *= inv;
      }
    }
    // Local evidence at t: own emission times the children's moves t -> t+1, each
    // P_d(jd | ..., s^c_t = j) = eR(jd) euc[j][jd] / sum_k eR(k) euc[j][k]; eR(jd) does not depend on j.
    const rowE = t * N;
    if (kids.length > 0 && t + 1 < T) {
      for (let j = 0; j < N; j++) {
        num[j] = 1;
        den[j] = 1;
      }
      for (const kid of kids) {
        const Nd = kid.Nd;
        const id = kid.s[t];
        const jd = kid.s[t + 1];
        const e0 = kid.off[id];
        const deg = kid.off[id + 1] - e0;
        const rowD = (t + 1) * kid.nnz + e0;
        for (let k = 0; k < deg; k++) {
          eR[k] = kid.eW[rowD + k];
          tk[k] = kid.tgt[e0 + k];
        }
        for (let q = 0; q < kid.otherTab.length; q++) {
          const eu = kid.otherTab[q];
          const base = kid.otherStates[q][t] * Nd;
          for (let k = 0; k < deg; k++) eR[k] *= eu[base + tk[k]];
        }
        const euc = kid.euc;
        if (deg === 3) {
          // The loop topology's usual out-degree, unrolled (the hottest loop of training).
          const r0 = eR[0];
          const r1 = eR[1];
          const r2 = eR[2];
          const t0 = tk[0];
          const t1 = tk[1];
          const t2 = tk[2];
          for (let j = 0, base = 0; j < N; j++, base += Nd) {
            num[j] *= euc[base + jd];
            den[j] *= r0 * euc[base + t0] + r1 * euc[base + t1] + r2 * euc[base + t2];
          }
        } else
          for (let j = 0; j < N; j++) {
            const base = j * Nd;
            let dsum = 0;
            for (let k = 0; k < deg; k++) dsum += eR[k] * euc[base + tk[k]];
            num[j] *= euc[base + jd];
            den[j] *= dsum;
          }
      }
      let mx = 0;
      for (let j = 0; j < N; j++) {
        const v = (eB[rowE + j] * num[j]) / den[j];
        E[rowE + j] = v;
        if (v > mx) mx = v;
      }
      const inv = mx > 0 ? 1 / mx : 1;
      for (let j = 0; j < N; j++) E[rowE + j] = Math.max(E[rowE + j] * inv, 1e-300);
    } else for (let j = 0; j < N; j++) E[rowE + j] = eB[rowE + j];
  }
}

/** Scaled forward filter of algorithms.md 1.2 on ws.A / ws.E; ws.scale[t] = c_t. */
function forwardFilter(m: CoupledStructure, seq: SequenceFrames, c: number, ws: FfbsWorkspace): void {
  const { T } = seq;
  const ch = m.chains[c];
  const { N, nnz, src, predOff, predEdge, pi } = ch;
  const { alpha, A, E, scale } = ws;
  for (let t = 0; t < T; t++) {
    const row = t * N;
    let sum = 0;
    if (t === 0) {
      for (let j = 0; j < N; j++) {
        alpha[j] = pi[j] * E[j];
        sum += alpha[j];
      }
    } else {
      const prev = row - N;
      const rowA = t * nnz;
      let sumPrior = 0;
      for (let j = 0; j < N; j++) {
        let s = 0;
        for (let q = predOff[j]; q < predOff[j + 1]; q++) {
          const e = predEdge[q];
          s += alpha[prev + src[e]] * A[rowA + e];
        }
        sumPrior += s;
        alpha[row + j] = s * E[row + j];
        sum += alpha[row + j];
      }
      if (!(sum > 0) && sumPrior > 0) {
        // Evidence underflowed on every reachable state: keep the prior so the path stays in the topology.
        for (let j = 0; j < N; j++) {
          let s = 0;
          for (let q = predOff[j]; q < predOff[j + 1]; q++)
            s += alpha[prev + src[predEdge[q]]] * A[rowA + predEdge[q]];
          alpha[row + j] = s;
        }
        sum = sumPrior;
      }
    }
    if (!(sum > 0)) {
      for (let j = 0; j < N; j++) alpha[row + j] = t === 0 ? pi[j] : 1 / N;
      sum = 1;
    }
    scale[t] = sum;
    const inv = 1 / sum;
    for (let j = 0; j < N; j++) alpha[row + j] *= inv;
  }
}

/**
 * Redraw chain c's whole path from its exact full conditional. If `gamma` is given, the smoothed
 * conditional occupancies gamma^c_t(j) (Rao-Blackwellised marginals, 3.2 (a)) are added into it (T x N).
 */
export function ffbsChain(
  m: CoupledStructure,
  seq: SequenceFrames,
  states: Int16Array[],
  c: number,
  rng: Rng,
  ws: FfbsWorkspace,
  coupled = true,
  gamma?: Float64Array,
): void {
  conditionalChain(m, seq, states, c, ws, coupled);
  forwardFilter(m, seq, c, ws);
  if (gamma) smooth(m, seq, c, ws, gamma);
  // Backward sampling (FFBS) is the shared core's, on this chain's conditional transitions ws.A.
  sampleBackward(m.chains[c].topo, ws.alpha, seq.T, ws.A, m.chains[c].nnz, rng, states[c]);
}

/** Backward pass with the filter's scales; adds gamma_t(j) = alpha_t(j) beta_t(j) into `gamma`. */
function smooth(
  m: CoupledStructure,
  seq: SequenceFrames,
  c: number,
  ws: FfbsWorkspace,
  gamma: Float64Array,
): void {
  const { T } = seq;
  const { N, nnz, off, tgt } = m.chains[c];
  const { alpha, A, E, scale, beta } = ws;
  // beta double-buffered in ws.beta: cur = beta_t, nxt = beta_{t+1}.
  let cur = 0;
  for (let j = 0; j < N; j++) beta[j] = 1;
  for (let t = T - 1; t >= 0; t--) {
    if (t < T - 1) {
      const nxt = cur;
      cur = cur === 0 ? N : 0;
      const rowA = (t + 1) * nnz;
      const rowE = (t + 1) * N;
      const inv = 1 / scale[t + 1];
      for (let i = 0; i < N; i++) {
        let s = 0;
        for (let e = off[i]; e < off[i + 1]; e++) s += A[rowA + e] * E[rowE + tgt[e]] * beta[nxt + tgt[e]];
        beta[cur + i] = s * inv;
      }
    }
    let z = 0;
    for (let j = 0; j < N; j++) z += alpha[t * N + j] * beta[cur + j];
    const iz = z > 0 ? 1 / z : 0;
    for (let j = 0; j < N; j++) gamma[t * N + j] += alpha[t * N + j] * beta[cur + j] * iz;
  }
}

/** One sweep: every chain once, in a random order (algorithms.md 3.3 step 3). */
export function gibbsSweep(
  m: CoupledStructure,
  seq: SequenceFrames,
  states: Int16Array[],
  rng: Rng,
  ws: FfbsWorkspace,
  order: Int32Array,
): void {
  const C = m.C;
  for (let c = 0; c < C; c++) order[c] = c;
  for (let c = C - 1; c > 0; c--) {
    const k = rng.int(c + 1);
    const tmp = order[c];
    order[c] = order[k];
    order[k] = tmp;
  }
  for (let q = 0; q < C; q++) ffbsChain(m, seq, states, order[q], rng, ws, true);
}

/** Initial paths: one FFBS draw per chain from its own TPLHMM posterior (U ignored; 3.3 step 2). */
export function initialPaths(
  m: CoupledStructure,
  seq: SequenceFrames,
  rng: Rng,
  ws: FfbsWorkspace,
): Int16Array[] {
  const states = m.chains.map(() => new Int16Array(seq.T));
  for (let c = 0; c < m.C; c++) ffbsChain(m, seq, states, c, rng, ws, false);
  return states;
}

/** log P(S_{0:T-1}, y) of one joint path (complete-data log-likelihood), for MCEM diagnostics. */
export function pathLogJoint(m: CoupledStructure, seq: SequenceFrames, states: Int16Array[]): number {
  const { T } = seq;
  let ll = pathLogTransitions(m, seq, states);
  for (let c = 0; c < m.C; c++) {
    const ch = m.chains[c];
    const { eB, logBMax } = seq.frames[c];
    const s = states[c];
    ll += Math.log(ch.pi[s[0]]);
    for (let t = 0; t < T; t++) ll += Math.log(eB[t * ch.N + s[t]]) + logBMax[t];
  }
  return ll;
}

/** sum over t >= 1 and chains of log P(s^c_t | S_{t-1}, phi_t): the only part of log P(S, y) that U changes. */
export function pathLogTransitions(m: CoupledStructure, seq: SequenceFrames, states: Int16Array[]): number {
  const { T } = seq;
  const C = m.C;
  let ll = 0;
  for (let c = 0; c < C; c++) {
    const ch = m.chains[c];
    const { N, nnz, off, tgt } = ch;
    const { eW } = seq.frames[c];
    const s = states[c];
    for (let t = 1; t < T; t++) {
      const i = s[t - 1];
      let num = 0;
      let den = 0;
      for (let e = off[i]; e < off[i + 1]; e++) {
        let v = eW[t * nnz + e];
        for (let d = 0; d < C; d++) if (d !== c) v *= m.eU[c][d]![states[d][t - 1] * N + tgt[e]];
        den += v;
        if (tgt[e] === s[t]) num = v;
      }
      ll += Math.log(num / den);
    }
  }
  return ll;
}

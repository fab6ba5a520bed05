/**
 * Fully adapted particle filter for the CTPLHMM likelihood (algorithms.md 3.5). Given S_{t-1} the chains
 * at t are independent and each emission depends on its own chain only, so the locally optimal proposal
 * is exact: Z^c_t = sum_j P(s^c_t = j | S_{t-1}, phi_t) b^c_j(y^c_t), the incremental weight is
 * prod_c Z^c_t, particles are resampled on it first (systematic resampling at every frame), then each
 * s^c_t is drawn proportional to P * b. log p(y) ~= sum_t log mean_m w^m_t (unbiased for p(y)).
 */
import { categoricalIndex, type Rng } from '../../core/prng.ts';
import type { CoupledStructure, SequenceFrames } from './structure.ts';

export function particleLogLikelihood(m: CoupledStructure, seq: SequenceFrames, M: number, rng: Rng): number {
  const C = m.C;
  const { T } = seq;
  let maxDeg = 0;
  let maxN = 0;
  for (const ch of m.chains) {
    maxDeg = Math.max(maxDeg, ch.maxDeg);
    maxN = Math.max(maxN, ch.N);
  }
  let cur = new Int16Array(M * C);
  let nxt = new Int16Array(M * C);
  const prop = new Float64Array(M * C * maxDeg);
  const logW = new Float64Array(M);
  const w = new Float64Array(M);
  const ebeta = new Float64Array(maxN);
  const anc = new Int32Array(M);
  const pj = new Float64Array(maxN);
  let ll = 0;
  // t = 0: no previous state, chains independent under pi.
  for (let c = 0; c < C; c++) {
    const ch = m.chains[c];
    const { eB, logBMax } = seq.frames[c];
    let z = 0;
    for (let j = 0; j < ch.N; j++) {
      pj[j] = ch.pi[j] * eB[j];
      z += pj[j];
    }
    ll += Math.log(z) + logBMax[0];
    for (let p = 0; p < M; p++) cur[p * C + c] = rng.categorical(pj, ch.N);
  }
  for (let t = 1; t < T; t++) {
    let mxLog = Number.NEGATIVE_INFINITY;
    for (let p = 0; p < M; p++) {
      let lw = 0;
      for (let c = 0; c < C; c++) {
        const ch = m.chains[c];
        const { N, nnz, off, tgt } = ch;
        const { eB, eW } = seq.frames[c];
        for (let j = 0; j < N; j++) ebeta[j] = 1;
        for (let d = 0; d < C; d++) {
          if (d === c) continue;
          const eu = m.eU[c][d]!;
          const base = cur[p * C + d] * N;
          for (let j = 0; j < N; j++) ebeta[j] *= eu[base + j];
        }
        const i = cur[p * C + c];
        const o = (p * C + c) * maxDeg;
        let zp = 0;
        let zpb = 0;
        for (let e = off[i]; e < off[i + 1]; e++) {
          const v = eW[t * nnz + e] * ebeta[tgt[e]];
          zp += v;
          const vb = v * eB[t * N + tgt[e]];
          prop[o + e - off[i]] = vb;
          zpb += vb;
        }
        lw += Math.log(zpb / zp);
      }
      logW[p] = lw;
      if (lw > mxLog) mxLog = lw;
    }
    let sum = 0;
    for (let p = 0; p < M; p++) {
      w[p] = Math.exp(logW[p] - mxLog);
      sum += w[p];
    }
    ll += mxLog + Math.log(sum / M);
    for (let c = 0; c < C; c++) ll += seq.frames[c].logBMax[t];
    // Systematic resampling on the look-ahead weights.
    const u0 = rng.next() / M;
    let acc = w[0] / sum;
    let a = 0;
    for (let p = 0; p < M; p++) {
      const u = u0 + p / M;
      while (u > acc && a < M - 1) acc += w[++a] / sum;
      anc[p] = a;
    }
    for (let p = 0; p < M; p++) {
      const q = anc[p];
      for (let c = 0; c < C; c++) {
        const ch = m.chains[c];
        const i = cur[q * C + c];
        const e0 = ch.off[i];
        const deg = ch.off[i + 1] - e0;
        const o = (q * C + c) * maxDeg;
        const k = categoricalIndex(rng.next(), prop, deg, o);
        nxt[p * C + c] = ch.tgt[e0 + k];
      }
    }
    const tmp = cur;
    cur = nxt;
    nxt = tmp;
  }
  return ll;
}

/**
 * Typed-array form of a CTPLHMM (algorithms.md 3.3) shared by the sampler, the particle filter, the
 * exact product-space reference and the M-step. Chain c's logit of target j = succ_c[i][k] is
 *   eta^c_t(j) = W_c[i][k] . phi_t + sum_{d != c} U[c][d][s^d_{t-1}][j]
 * and P(s^c_t = j | S_{t-1}, phi_t) is the softmax of eta over succ_c[i] only (topology zeros kept).
 * Everything that does not change inside an E-step is exponentiated once (exp(W.phi) per frame and edge,
 * exp(U) per table), so the inner loops are multiply-adds (algorithms.md 3.4: "precompute normalisers").
 */
import { FormatError } from '../../core/errors.ts';
import { compileTopology, type Topology } from '../forward-backward.ts';
import type { CtplhmmParams, TplhmmParams } from '../model-types.ts';

const LOG_SQRT_2PI = 0.5 * Math.log(2 * Math.PI);
/**
 * |U| is clamped here so that the products of exp(U) factors over parents and children (at most about
 * 2 (C-1)^2 of them for C = 6) stay below exp(709) in the samplers.
 */
export const U_LIMIT = 12;

/**
 * One chain as flat edge lists: edge e goes src[e] -> tgt[e]; the edges of state i are off[i]..off[i+1].
 * The arrays are those of `topo` (compileTopology), under the coupled code's short names.
 */
export interface ChainStructure {
  topo: Topology;
  N: number;
  D: number;
  nnz: number;
  off: Int32Array;
  src: Int32Array;
  tgt: Int32Array;
  /** Edges into state j: predEdge[predOff[j] .. predOff[j+1]]. */
  predOff: Int32Array;
  predEdge: Int32Array;
  /** W[e*D + f]. */
  W: Float64Array;
  pi: Float64Array;
  means: Float64Array;
  sds: Float64Array;
  /** Largest out-degree. */
  maxDeg: number;
}

export interface CoupledStructure {
  C: number;
  chains: ChainStructure[];
  /** U[c][d] flat [parentState * N_c + childTarget] (parent d, child c); null on the diagonal. */
  U: (Float64Array | null)[][];
  /** exp(U[c][d]) with the same layout. */
  eU: (Float64Array | null)[][];
}

function show(v: unknown): string {
  if (v === undefined) return 'nothing';
  const s = typeof v === 'string' ? JSON.stringify(v) : (JSON.stringify(v) ?? String(v));
  return s.length > 60 ? `${s.slice(0, 57)}...` : s;
}

export function bad(file: string, at: string, expected: string, found: unknown): FormatError {
  return new FormatError(file, at, expected, show(found));
}

function where(path: string): string {
  return `CtplhmmParams${path}`;
}

export function compileChain(p: TplhmmParams, path = ''): ChainStructure {
  const N = p.nStates;
  const D = p.featureDim;
  const file = 'CtplhmmParams';
  if (!Number.isInteger(N) || N < 1) throw bad(file, where(`${path}.nStates`), 'integer >= 1', N);
  if (!Number.isInteger(D) || D < 1) throw bad(file, where(`${path}.featureDim`), 'integer >= 1', D);
  for (const [name, arr] of [
    ['succ', p.succ],
    ['means', p.means],
    ['sds', p.sds],
    ['pi', p.pi],
    ['W', p.W],
  ] as const) {
    if (!Array.isArray(arr) || arr.length !== N)
      throw bad(file, where(`${path}.${name}`), `array of ${N}`, Array.isArray(arr) ? arr.length : arr);
  }
  let maxDeg = 0;
  for (let i = 0; i < N; i++) {
    const row = p.succ[i];
    if (!Array.isArray(row) || row.length < 1)
      throw bad(file, where(`${path}.succ[${i}]`), 'non-empty successor list', row);
    maxDeg = Math.max(maxDeg, row.length);
    const seen = new Set<number>();
    for (let k = 0; k < row.length; k++) {
      const j = row[k];
      if (!Number.isInteger(j) || j < 0 || j >= N || seen.has(j))
        throw bad(file, where(`${path}.succ[${i}][${k}]`), `distinct state index in [0, ${N})`, j);
      seen.add(j);
    }
  }
  // The one chain compiler (forward-backward.ts), once the successor lists are known to be valid.
  const topo = compileTopology(p.succ);
  const { nnz, rowStart: off, source: src, target: tgt, predStart: predOff, predEdge } = topo;
  const W = new Float64Array(nnz * D);
  for (let i = 0; i < N; i++) {
    const row = p.succ[i];
    const wi = p.W[i];
    if (!Array.isArray(wi) || wi.length !== row.length)
      throw bad(file, where(`${path}.W[${i}]`), `array of ${row.length} (one per successor)`, wi?.length);
    for (let k = 0; k < row.length; k++) {
      const e = off[i] + k;
      const w = wi[k];
      if (!Array.isArray(w) || w.length !== D)
        throw bad(file, where(`${path}.W[${i}][${k}]`), `array of ${D} numbers`, w?.length);
      for (let f = 0; f < D; f++) {
        if (!Number.isFinite(w[f]))
          throw bad(file, where(`${path}.W[${i}][${k}][${f}]`), 'finite number', w[f]);
        W[e * D + f] = w[f];
      }
    }
  }
  const pi = new Float64Array(N);
  const means = new Float64Array(N);
  const sds = new Float64Array(N);
  let piSum = 0;
  for (let j = 0; j < N; j++) {
    if (!(p.pi[j] >= 0)) throw bad(file, where(`${path}.pi[${j}]`), 'probability >= 0', p.pi[j]);
    if (!(p.sds[j] > 0)) throw bad(file, where(`${path}.sds[${j}]`), 'standard deviation > 0', p.sds[j]);
    if (!Number.isFinite(p.means[j]))
      throw bad(file, where(`${path}.means[${j}]`), 'finite number', p.means[j]);
    pi[j] = p.pi[j];
    piSum += pi[j];
    means[j] = p.means[j];
    sds[j] = p.sds[j];
  }
  if (!(piSum > 0)) throw bad(file, where(`${path}.pi`), 'start distribution with positive sum', piSum);
  for (let j = 0; j < N; j++) pi[j] /= piSum;
  return { N, D, nnz, off, src, tgt, predOff, predEdge, W, pi, means, sds, maxDeg, topo };
}

export function compileCoupled(params: CtplhmmParams): CoupledStructure {
  const file = 'CtplhmmParams';
  if (!Array.isArray(params.chains) || params.chains.length < 1)
    throw bad(file, where('.chains'), 'non-empty array of chains', params.chains);
  const chains = params.chains.map((ch, c) => compileChain(ch, `.chains[${c}]`));
  const C = chains.length;
  if (!Array.isArray(params.U) || params.U.length !== C)
    throw bad(file, where('.U'), `array of ${C}`, Array.isArray(params.U) ? params.U.length : params.U);
  const U: (Float64Array | null)[][] = [];
  const eU: (Float64Array | null)[][] = [];
  for (let c = 0; c < C; c++) {
    const Nc = chains[c].N;
    U.push([]);
    eU.push([]);
    const row = params.U[c];
    if (!Array.isArray(row) || row.length !== C)
      throw bad(file, where(`.U[${c}]`), `array of ${C}`, Array.isArray(row) ? row.length : row);
    for (let d = 0; d < C; d++) {
      if (d === c) {
        U[c].push(null);
        eU[c].push(null);
        continue;
      }
      const Nd = chains[d].N;
      const tab = row[d];
      if (!Array.isArray(tab) || tab.length !== Nd)
        throw bad(file, where(`.U[${c}][${d}]`), `array of ${Nd} rows (parent states)`, tab?.length);
      const flat = new Float64Array(Nd * Nc);
      for (let p = 0; p < Nd; p++) {
        const r = tab[p];
        if (!Array.isArray(r) || r.length !== Nc)
          throw bad(file, where(`.U[${c}][${d}][${p}]`), `array of ${Nc} (child targets)`, r?.length);
        for (let j = 0; j < Nc; j++) {
          if (!Number.isFinite(r[j]))
            throw bad(file, where(`.U[${c}][${d}][${p}][${j}]`), 'finite number', r[j]);
          flat[p * Nc + j] = Math.max(-U_LIMIT, Math.min(U_LIMIT, r[j]));
        }
      }
      U[c].push(flat);
      eU[c].push(expArray(flat));
    }
  }
  return { C, chains, U, eU };
}

export function expArray(a: Float64Array): Float64Array {
  const out = new Float64Array(a.length);
  for (let i = 0; i < a.length; i++) out[i] = Math.exp(a[i]);
  return out;
}

/** Refresh eU after U changed. */
export function refreshExpU(m: CoupledStructure): void {
  for (let c = 0; c < m.C; c++)
    for (let d = 0; d < m.C; d++) {
      const u = m.U[c][d];
      if (u) {
        for (let i = 0; i < u.length; i++) u[i] = Math.max(-U_LIMIT, Math.min(U_LIMIT, u[i]));
        m.eU[c][d] = expArray(u);
      }
    }
}

/** Back to the plain-JSON parameter shape. */
export function toParams(m: CoupledStructure, template: CtplhmmParams): CtplhmmParams {
  const chains = m.chains.map((ch, c) => {
    const base = template.chains[c];
    const W: number[][][] = [];
    for (let i = 0; i < ch.N; i++) {
      const row: number[][] = [];
      for (let e = ch.off[i]; e < ch.off[i + 1]; e++)
        row.push(Array.from(ch.W.subarray(e * ch.D, (e + 1) * ch.D)));
      W.push(row);
    }
    return {
      ...base,
      succ: base.succ.map((r) => r.slice()),
      means: Array.from(ch.means),
      sds: Array.from(ch.sds),
      pi: Array.from(ch.pi),
      W,
    };
  });
  const U: number[][][][] = [];
  for (let c = 0; c < m.C; c++) {
    const Nc = m.chains[c].N;
    const row: number[][][] = [];
    for (let d = 0; d < m.C; d++) {
      const u = m.U[c][d];
      if (!u) {
        row.push([]);
        continue;
      }
      const tab: number[][] = [];
      for (let p = 0; p < m.chains[d].N; p++) tab.push(Array.from(u.subarray(p * Nc, (p + 1) * Nc)));
      row.push(tab);
    }
    U.push(row);
  }
  return { chains, U };
}

/**
 * Per-sequence data that stays fixed while the parameters stay fixed: scaled emissions
 * eB[t*N + j] = exp(log b_j(y_t) - bMax[t]) in (0, 1] (algorithms.md 1.2) and the own-chain factors
 * eW[t*nnz + e] = exp(W_e . phi_t - max over the edges of src[e]), which only rescales each softmax row.
 */
export interface ChainFrames {
  T: number;
  eB: Float64Array;
  logBMax: Float64Array;
  eW: Float64Array;
}

export function emissionFrames(
  ch: ChainStructure,
  y: ArrayLike<number>,
): { eB: Float64Array; logBMax: Float64Array } {
  const T = y.length;
  const N = ch.N;
  const eB = new Float64Array(T * N);
  const logBMax = new Float64Array(T);
  const logB = new Float64Array(N);
  for (let t = 0; t < T; t++) {
    let m = Number.NEGATIVE_INFINITY;
    const yt = y[t];
    for (let j = 0; j < N; j++) {
      const z = (yt - ch.means[j]) / ch.sds[j];
      logB[j] = -0.5 * z * z - Math.log(ch.sds[j]) - LOG_SQRT_2PI;
      if (logB[j] > m) m = logB[j];
    }
    logBMax[t] = m;
    for (let j = 0; j < N; j++) eB[t * N + j] = Math.max(Math.exp(logB[j] - m), 1e-300);
  }
  return { eB, logBMax };
}

/** Own-chain softmax factors for T frames; phi null means bias-only features (phi_t = [1, 0, ...]). */
export function ownFactors(
  ch: ChainStructure,
  phi: ArrayLike<number>[] | null,
  T: number,
  out?: Float64Array,
): Float64Array {
  const { nnz, D, N, off, W } = ch;
  const eW = out && out.length === T * nnz ? out : new Float64Array(T * nnz);
  const logit = new Float64Array(ch.maxDeg);
  for (let t = 0; t < T; t++) {
    const ph = phi ? phi[t] : null;
    for (let i = 0; i < N; i++) {
      let m = Number.NEGATIVE_INFINITY;
      for (let e = off[i]; e < off[i + 1]; e++) {
        let v = W[e * D];
        if (ph) for (let f = 1; f < D; f++) v += W[e * D + f] * ph[f];
        logit[e - off[i]] = v;
        if (v > m) m = v;
      }
      for (let e = off[i]; e < off[i + 1]; e++) eW[t * nnz + e] = Math.exp(logit[e - off[i]] - m);
    }
  }
  return eW;
}

export function checkSequence(
  m: CoupledStructure,
  obs: ArrayLike<number>[],
  phi: ArrayLike<number>[] | null,
  file: string,
): number {
  if (!Array.isArray(obs) || obs.length !== m.C)
    throw bad(
      file,
      'obs',
      `one observation array per stream (${m.C})`,
      Array.isArray(obs) ? obs.length : obs,
    );
  const T = obs[0].length;
  for (let c = 0; c < m.C; c++) {
    if (obs[c].length !== T) throw bad(file, `obs[${c}]`, `length ${T} (same as stream 0)`, obs[c].length);
    for (let t = 0; t < T; t++)
      if (!Number.isFinite(obs[c][t])) throw bad(file, `obs[${c}][${t}]`, 'finite number', obs[c][t]);
  }
  if (phi) {
    if (phi.length !== T) throw bad(file, 'phi', `one feature vector per frame (${T})`, phi.length);
    const D = Math.max(...m.chains.map((ch) => ch.D));
    for (let t = 0; t < T; t++) {
      const row = phi[t];
      if (!row || row.length < D) throw bad(file, `phi[${t}]`, `at least ${D} features`, row?.length);
      for (let f = 0; f < D; f++)
        if (!Number.isFinite(row[f])) throw bad(file, `phi[${t}][${f}]`, 'finite number', row[f]);
    }
  }
  return T;
}

/** One sequence as the samplers see it; `frames[c].eW` must be refreshed whenever W changes. */
export interface SequenceFrames {
  T: number;
  phi: ArrayLike<number>[] | null;
  frames: ChainFrames[];
}

export function prepareSequence(
  m: CoupledStructure,
  obs: ArrayLike<number>[],
  phi: ArrayLike<number>[] | null,
  file = 'CoupledSequence',
): SequenceFrames {
  const T = checkSequence(m, obs, phi, file);
  if (T < 1) throw bad(file, 'obs[0]', 'at least one frame', T);
  const frames = m.chains.map((ch, c) => {
    const { eB, logBMax } = emissionFrames(ch, obs[c]);
    return { T, eB, logBMax, eW: ownFactors(ch, phi, T) };
  });
  return { T, phi, frames };
}

/** Recompute the own-chain softmax factors after W changed. */
export function refreshOwnFactors(m: CoupledStructure, seq: SequenceFrames): void {
  for (let c = 0; c < m.C; c++) {
    const f = seq.frames[c];
    f.eW = ownFactors(m.chains[c], seq.phi, seq.T, f.eW);
  }
}

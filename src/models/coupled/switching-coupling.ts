/**
 * The CTPLHMM on carried chains (switching-chains.ts): chain c's logit of target j at frame t is
 *   W^{g(t)}_c[i][k] . phi_t + sum_{d != c} U[c][d][s^d_{t-1}][j]            (algorithms.md 3.3)
 * with g(t) the generator active at t. The own-chain weights W^g are each generator's switching TPLHMM,
 * kept as they are; the coupling U is one table per stream pair, shared by all generators (how the head
 * follows the torso is a property of the body, not of the phone), learned by Monte Carlo EM over whole
 * episodes: blocked Gibbs with per-stream FFBS (gibbs-ffbs.ts, unchanged: it reads each frame's emissions
 * and own-chain factors eW, which here come from that frame's generator) and an M-step on U alone, a ridge-penalised
 * multinomial logistic regression with the own-chain logits as offsets, by L-BFGS.
 */
import { Rng } from '../../core/prng.ts';
import type { CtplhmmParams, TplhmmParams } from '../model-types.ts';
import { initCoupled } from '../coupled-tplhmm.ts';
import { gibbsSweep, initialPaths, makeWorkspace } from './gibbs-ffbs.ts';
import { minimizeLbfgs } from './lbfgs.ts';
import {
  type ChainStructure,
  type CoupledStructure,
  compileChain,
  compileCoupled,
  emissionFrames,
  ownFactors,
  refreshExpU,
  type SequenceFrames,
} from './structure.ts';

export interface SwitchingCoupledSequence {
  /** obs[c] = stream c's shake, T values. */
  obs: ArrayLike<number>[];
  /** group[t] = generator active at frame t. */
  group: Int32Array;
  /** phi_t, T * D row-major. */
  phi: Float64Array;
}

export interface SwitchingCouplingOptions {
  /** MCEM iterations (default 8). */
  iterations?: number;
  /** Gibbs sweeps before the first samples (default 10), then between iterations (default 2). */
  burnIn?: number;
  sweeps?: number;
  /** Samples kept per iteration (default 3). */
  keep?: number;
  /** Ridge on U (default 10, the value of the per-phone CTPLHMM). */
  lambdaU?: number;
  seed?: number;
  onIteration?: (iteration: number, objective: number) => void;
}

/** Each frame's emissions and own-chain factors from the chain of that frame's generator. */
export function switchingFrames(
  m: CoupledStructure,
  byGroup: readonly ChainStructure[][],
  seq: SwitchingCoupledSequence,
): SequenceFrames {
  const T = seq.group.length;
  const D = byGroup[0][0].D;
  const frames = m.chains.map((ch, c) => {
    const eB = new Float64Array(T * ch.N);
    const logBMax = new Float64Array(T);
    const eW = new Float64Array(T * ch.nnz);
    for (let a = 0; a < T; ) {
      let b = a + 1;
      while (b < T && seq.group[b] === seq.group[a]) b++;
      const own = byGroup[seq.group[a]][c];
      const e = emissionFrames(own, Array.prototype.slice.call(seq.obs[c], a, b));
      eB.set(e.eB, a * ch.N);
      logBMax.set(e.logBMax, a);
      const rows = Array.from({ length: b - a }, (_, t) => seq.phi.subarray((a + t) * D, (a + t + 1) * D));
      eW.set(ownFactors(own, rows, b - a), a * ch.nnz);
      a = b;
    }
    return { T, eB, logBMax, eW };
  });
  return { T, phi: null, frames };
}

interface ChainExamples {
  /** n examples: base logits (own chain, log eW) per successor, padded to maxDeg. */
  base: number[];
  /** parent states, C per example (own chain's slot unused). */
  parents: number[];
  /** first edge of the source row, out-degree, chosen successor. */
  row: number[];
  deg: number[];
  chosen: number[];
}

/**
 * Learns the shared coupling U. chainsByGroup[g][c] are the generators' TPLHMM chains (same topology in every
 * group, emissions scaled by each generator's gain, switching-chains.ts). Returns U in CtplhmmParams layout.
 */
export function trainSwitchingCoupling(
  chainsByGroup: readonly TplhmmParams[][],
  seqs: readonly SwitchingCoupledSequence[],
  options: SwitchingCouplingOptions = {},
): { U: CtplhmmParams['U']; history: number[] } {
  const iterations = options.iterations ?? 8;
  const burnIn = options.burnIn ?? 10;
  const sweeps = options.sweeps ?? 2;
  const keep = options.keep ?? 3;
  const lambdaU = options.lambdaU ?? 10;
  const rng = new Rng(options.seed ?? 1).fork('switching-coupling');
  const m = compileCoupled(initCoupled(chainsByGroup[0] as TplhmmParams[]));
  const byGroup = chainsByGroup.map((chains) => chains.map((ch, c) => compileChain(ch, `.chains[${c}]`)));
  const C = m.C;
  const frames = seqs.map((s) => switchingFrames(m, byGroup, s));
  const ws = makeWorkspace(m, Math.max(1, ...frames.map((f) => f.T)));
  const order = new Int32Array(C);
  const states = frames.map((f, r) => initialPaths(m, f, rng.fork(`init:${r}`), ws));
  const history: number[] = [];
  for (let it = 0; it < iterations; it++) {
    const ex: ChainExamples[] = m.chains.map(() => ({ base: [], parents: [], row: [], deg: [], chosen: [] }));
    for (let r = 0; r < frames.length; r++) {
      const seq = frames[r];
      const st = states[r];
      const srng = rng.fork(`it:${it}:${r}`);
      for (let s = 0; s < (it === 0 ? burnIn : sweeps); s++) gibbsSweep(m, seq, st, srng, ws, order);
      for (let q = 0; q < keep; q++) {
        gibbsSweep(m, seq, st, srng, ws, order);
        for (let c = 0; c < C; c++) collect(m, seq, st, c, ex[c]);
      }
    }
    let objective = 0;
    for (let c = 0; c < C; c++) objective += mStepU(m, c, ex[c], lambdaU / keep);
    refreshExpU(m);
    history.push(objective);
    options.onIteration?.(it, objective);
  }
  const U = m.U.map((row, c) =>
    row.map((u, d) =>
      u === null
        ? []
        : Array.from({ length: m.chains[d].N }, (_, p) =>
            Array.from(u.subarray(p * m.chains[c].N, (p + 1) * m.chains[c].N)),
          ),
    ),
  );
  return { U, history };
}

function collect(
  m: CoupledStructure,
  seq: SequenceFrames,
  st: Int16Array[],
  c: number,
  ex: ChainExamples,
): void {
  const ch = m.chains[c];
  const { nnz, off, tgt, maxDeg } = ch;
  const eW = seq.frames[c].eW;
  const s = st[c];
  for (let t = 1; t < seq.T; t++) {
    const i = s[t - 1];
    const deg = off[i + 1] - off[i];
    if (deg < 2) continue;
    let chosen = 0;
    for (let k = 0; k < deg; k++) {
      ex.base.push(Math.log(eW[t * nnz + off[i] + k]));
      if (tgt[off[i] + k] === s[t]) chosen = k;
    }
    for (let k = deg; k < maxDeg; k++) ex.base.push(0);
    for (let d = 0; d < m.C; d++) ex.parents.push(st[d][t - 1]);
    ex.row.push(off[i]);
    ex.deg.push(deg);
    ex.chosen.push(chosen);
  }
}

/** M-step of chain c's coupling tables: min -sum log p(chosen) + lambda/2 ||U||^2 (per kept sample). */
function mStepU(m: CoupledStructure, c: number, ex: ChainExamples, lambda: number): number {
  const C = m.C;
  const ch = m.chains[c];
  const Nc = ch.N;
  const { tgt, maxDeg } = ch;
  const parents: number[] = [];
  const offsets: number[] = [];
  let size = 0;
  for (let d = 0; d < C; d++)
    if (d !== c) {
      parents.push(d);
      offsets.push(size);
      size += m.chains[d].N * Nc;
    }
  const x0 = new Float64Array(size);
  for (const [q, d] of parents.entries()) x0.set(m.U[c][d]!, offsets[q]);
  const n = ex.row.length;
  const base = Float64Array.from(ex.base);
  const par = Int16Array.from(ex.parents);
  const eta = new Float64Array(maxDeg);
  const f = (x: Float64Array, grad: Float64Array): number => {
    grad.fill(0);
    let v = 0;
    for (let q = 0; q < size; q++) {
      v += 0.5 * lambda * x[q] * x[q];
      grad[q] = lambda * x[q];
    }
    for (let e = 0; e < n; e++) {
      const deg = ex.deg[e];
      const row = ex.row[e];
      let mx = Number.NEGATIVE_INFINITY;
      for (let k = 0; k < deg; k++) {
        let a = base[e * maxDeg + k];
        const j = tgt[row + k];
        for (let q = 0; q < parents.length; q++) a += x[offsets[q] + par[e * C + parents[q]] * Nc + j];
        eta[k] = a;
        if (a > mx) mx = a;
      }
      let z = 0;
      for (let k = 0; k < deg; k++) z += eta[k] = Math.exp(eta[k] - mx);
      const kc = ex.chosen[e];
      v -= Math.log(eta[kc] / z);
      for (let k = 0; k < deg; k++) {
        const gk = eta[k] / z - (k === kc ? 1 : 0);
        if (gk === 0) continue;
        const j = tgt[row + k];
        for (let q = 0; q < parents.length; q++) grad[offsets[q] + par[e * C + parents[q]] * Nc + j] += gk;
      }
    }
    return v;
  };
  const res = minimizeLbfgs(f, x0, { maxIter: 25 });
  for (const [q, d] of parents.entries())
    m.U[c][d]!.set(res.x.subarray(offsets[q], offsets[q] + m.chains[d].N * Nc));
  return res.f;
}

/**
 * Annealed importance sampling (Neal 2001, "Annealed importance sampling", Stat. Comput. 11) for the
 * CTPLHMM likelihood, bridging from the independent TPLHMMs (U = 0), whose likelihood and posterior are
 * exact, to the coupled model through p_beta = the model with U scaled by beta, 0 = beta_0 < ... < beta_K = 1:
 *   S ~ p_0(S | y) exactly (one FFBS draw per chain);
 *   for k = 1..K: log w += log p_{beta_k}(S, y) - log p_{beta_{k-1}}(S, y); S <- blocked-Gibbs sweep at beta_k;
 *   p_1(y) / p_0(y) = E[w]  (unbiased), so log p_1(y) ~= log p_0(y) + log mean_r w_r.
 * Only the transition terms differ between temperatures, so emissions and pi cancel in the increments.
 *
 * Why next to the particle filter of 3.5: with trained loop HMMs (back-transitions ~1e-6, several states
 * sharing one interval Gaussian) the data can require a rare move whose need shows only frames later.
 * The fully adapted filter then loses every particle on the right path and its estimate falls far below
 * the truth; the exact per-chain FFBS start of AIS keeps those paths, and weak coupling only reweights them.
 */
import type { Rng } from '../../core/prng.ts';
import { exactPosterior } from './exact-product.ts';
import { gibbsSweep, initialPaths, makeWorkspace, pathLogTransitions } from './gibbs-ffbs.ts';
import { type CoupledStructure, type SequenceFrames, expArray } from './structure.ts';

/** The model with every U table multiplied by beta (chains shared). */
export function temperedStructure(m: CoupledStructure, beta: number): CoupledStructure {
  const U = m.U.map((row) => row.map((u) => (u ? u.map((v) => v * beta) : null)));
  const eU = U.map((row) => row.map((u) => (u ? expArray(u) : null)));
  return { C: m.C, chains: m.chains, U, eU };
}

/** Exact sum of the chains' own log-likelihoods (the U = 0 model). */
export function independentLogLik(m: CoupledStructure, seq: SequenceFrames): number {
  let ll = 0;
  for (let c = 0; c < m.C; c++) {
    const single: CoupledStructure = { C: 1, chains: [m.chains[c]], U: [[null]], eU: [[null]] };
    ll += exactPosterior(single, { T: seq.T, phi: seq.phi, frames: [seq.frames[c]] }).logLik;
  }
  return ll;
}

/** log w of one AIS run for `ladder` = tempered structures at beta_0 = 0 .. beta_K = 1. */
export function annealedLogWeight(
  ladder: CoupledStructure[],
  seq: SequenceFrames,
  rng: Rng,
  sweepsPerLevel = 1,
): number {
  const ws = makeWorkspace(ladder[0], seq.T);
  const order = new Int32Array(ladder[0].C);
  const states = initialPaths(ladder[0], seq, rng, ws);
  let logW = 0;
  for (let k = 1; k < ladder.length; k++) {
    logW += pathLogTransitions(ladder[k], seq, states) - pathLogTransitions(ladder[k - 1], seq, states);
    if (k < ladder.length - 1)
      for (let s = 0; s < sweepsPerLevel; s++) gibbsSweep(ladder[k], seq, states, rng, ws, order);
  }
  return logW;
}

/** beta_k = (k/K)^2: finer steps near U = 0, where the posterior changes fastest per unit of beta. */
export function annealingLadder(m: CoupledStructure, levels: number): CoupledStructure[] {
  const K = Math.max(1, Math.floor(levels));
  return Array.from({ length: K + 1 }, (_, k) => temperedStructure(m, (k / K) ** 2));
}

/**
 * Ancestral sampling of the joint state path (algorithms.md 3.3, "Synthesis needs no inference"):
 * at each frame every chain draws s^c_t from its softmax given S_{t-1} and phi_t. O(C^2 N) per frame.
 */
import type { Rng } from '../../core/prng.ts';
import type { CoupledStructure } from './structure.ts';

/**
 * `init` (optional) fixes S_0; otherwise s^c_0 ~ pi_c. Chains draw in index order with one rng.next()
 * each per frame, so a seed gives one path.
 */
export function ancestralPath(
  m: CoupledStructure,
  phi: ArrayLike<number>[] | null,
  T: number,
  rng: Rng,
  init?: ArrayLike<number>,
): Int32Array[] {
  const C = m.C;
  const out = m.chains.map(() => new Int32Array(T));
  if (T === 0) return out;
  const maxDeg = Math.max(...m.chains.map((ch) => ch.maxDeg));
  const logit = new Float64Array(maxDeg);
  for (let c = 0; c < C; c++) {
    const ch = m.chains[c];
    if (init) out[c][0] = init[c];
    else {
      let r = rng.next();
      let j = 0;
      for (; j < ch.N - 1; j++) {
        r -= ch.pi[j];
        if (r < 0) break;
      }
      out[c][0] = j;
    }
  }
  // Per chain: its parents' U tables in a dense list (no d == c test in the inner loop).
  const tabs = m.chains.map((_, c) => m.U[c].filter((u): u is Float64Array => u !== null));
  const parents = m.chains.map((_, c) => Int32Array.from(m.chains.map((__, d) => d).filter((d) => d !== c)));
  for (let t = 1; t < T; t++) {
    const ph = phi ? phi[t] : null;
    for (let c = 0; c < C; c++) {
      const ch = m.chains[c];
      const { N, D, off, tgt, W } = ch;
      const tab = tabs[c];
      const par = parents[c];
      const nPar = par.length;
      const i = out[c][t - 1];
      const e0 = off[i];
      const deg = off[i + 1] - e0;
      let mx = Number.NEGATIVE_INFINITY;
      for (let k = 0; k < deg; k++) {
        const e = e0 + k;
        let v = W[e * D];
        if (ph) for (let f = 1; f < D; f++) v += W[e * D + f] * ph[f];
        const j = tgt[e];
        for (let q = 0; q < nPar; q++) v += tab[q][out[par[q]][t - 1] * N + j];
        logit[k] = v;
        if (v > mx) mx = v;
      }
      let z = 0;
      for (let k = 0; k < deg; k++) {
        logit[k] = Math.exp(logit[k] - mx);
        z += logit[k];
      }
      let r = rng.next() * z;
      let k = 0;
      for (; k < deg - 1; k++) {
        r -= logit[k];
        if (r < 0) break;
      }
      out[c][t] = tgt[e0 + k];
    }
  }
  return out;
}

/** P(s^c_t = . | S_{t-1}, phi_t) over succ_c(s^c_{t-1}) (the model's conditional, for tests and tools). */
export function transitionProbabilities(
  m: CoupledStructure,
  c: number,
  prev: ArrayLike<number>,
  phi: ArrayLike<number> | null,
): Float64Array {
  const ch = m.chains[c];
  const i = prev[c];
  const e0 = ch.off[i];
  const deg = ch.off[i + 1] - e0;
  const p = new Float64Array(deg);
  let mx = Number.NEGATIVE_INFINITY;
  for (let k = 0; k < deg; k++) {
    const e = e0 + k;
    let v = ch.W[e * ch.D];
    if (phi) for (let f = 1; f < ch.D; f++) v += ch.W[e * ch.D + f] * phi[f];
    for (let d = 0; d < m.C; d++) if (d !== c) v += m.U[c][d]![prev[d] * ch.N + ch.tgt[e]];
    p[k] = v;
    if (v > mx) mx = v;
  }
  let z = 0;
  for (let k = 0; k < deg; k++) {
    p[k] = Math.exp(p[k] - mx);
    z += p[k];
  }
  for (let k = 0; k < deg; k++) p[k] /= z;
  return p;
}

/**
 * One loop chain compiled for sampling (synthesis): the topology from compileTopology plus flat weights,
 * built once per chain object (WeakMap), and the sampler of a state path from the model itself
 * (paper section 3 "Animation Synthesis": LHMM constant rows, TPLHMM rows softmax_k(W[i][k] . phi_t),
 * eq. 1). Every draw is rng.categorical's (categoricalIndex, softmax-draw.ts), one rng.next() per frame.
 */
import { categoricalIndex, type Rng } from '../core/prng.ts';
import { compileTopology } from './forward-backward.ts';
import type { LhmmParams, TplhmmParams } from './model-types.ts';
import { softmaxDraw, softmaxDraw2, softmaxDraw3 } from './softmax-draw.ts';
import { chainsKernel } from './wasm/sampler-kernels.ts';

export interface SamplerChain {
  N: number;
  /** The topology's CSR edges (forward-backward.ts Topology). */
  rowStart: Int32Array;
  target: Int32Array;
  /** TPLHMM: W per edge, D weights each (null for an LHMM). */
  W: Float64Array | null;
  D: number;
  /**
   * The rows without audio context: LHMM A, TPLHMM exp(W_e[0] - row max) (phi = [1, 0, ...]); the same
   * numbers, in the same order, as the per-frame computation, so precomputing them keeps the bits.
   */
  constW: Float64Array;
  pi: Float64Array;
  means: Float64Array;
  maxDeg: number;
}

const cache = new WeakMap<object, SamplerChain>();

function base(chain: LhmmParams | TplhmmParams, W: Float64Array | null, D: number, constW: Float64Array) {
  const topo = compileTopology(chain.succ);
  let maxDeg = 0;
  for (let i = 0; i < topo.nStates; i++) maxDeg = Math.max(maxDeg, topo.rowStart[i + 1] - topo.rowStart[i]);
  return {
    N: topo.nStates,
    rowStart: topo.rowStart,
    target: topo.target,
    W,
    D,
    constW,
    maxDeg,
    pi: Float64Array.from(chain.pi),
    means: Float64Array.from(chain.means),
  };
}

/** An LHMM chain's sampler tables (cached per chain object). */
export function constantChain(chain: LhmmParams): SamplerChain {
  let f = cache.get(chain);
  if (!f) {
    f = base(chain, null, 1, Float64Array.from(chain.A.flat()));
    cache.set(chain, f);
  }
  return f;
}

/** A TPLHMM chain's sampler tables (cached per chain object). */
export function featureChain(chain: TplhmmParams): SamplerChain {
  let f = cache.get(chain);
  if (f) return f;
  const D = chain.featureDim;
  const W = Float64Array.from(chain.W.flat(2));
  const constW = new Float64Array(W.length / D);
  let e = 0;
  for (const row of chain.W) {
    let mx = Number.NEGATIVE_INFINITY;
    for (const w of row) if (w[0] > mx) mx = w[0];
    for (const w of row) {
      const x = w[0] - mx;
      constW[e++] = x === 0 ? 1 : Math.exp(x);
    }
  }
  f = base(chain, W, D, constW);
  cache.set(chain, f);
  return f;
}

const listCache = new WeakMap<object, SamplerChain[]>();

/** The sampler tables of a model's chains (one per stream), cached per chains array. */
export function samplerChains(chains: readonly LhmmParams[] | readonly TplhmmParams[]): SamplerChain[] {
  let f = listCache.get(chains);
  if (!f) {
    f = chains.map((ch: LhmmParams | TplhmmParams) =>
      'A' in ch ? constantChain(ch) : featureChain(ch as TplhmmParams),
    );
    listCache.set(chains, f);
  }
  return f;
}

let scratch = new Float64Array(8);

/**
 * One chain's path for frames [a, a + T) of `out`: constant rows (LHMM, or a TPLHMM without context) or
 * the row of the current state from phi_t (phi row-major with `stride` values per frame of the whole
 * input, frame a + t at (a + t) * stride). The first state is `init` or drawn from pi; then one
 * rng.next() per frame.
 */
export function sampleChainInto(
  f: SamplerChain,
  phi: Float64Array | null,
  stride: number,
  T: number,
  rng: Rng,
  init: number | null,
  out: Int32Array,
  a: number,
): void {
  if (T === 0) return;
  const { rowStart, target, W, D, constW } = f;
  out[a] = init ?? rng.categorical(f.pi);
  if (!W || !phi) {
    let i = out[a];
    for (let t = 1; t < T; t++) {
      const e0 = rowStart[i];
      i = target[e0 + categoricalIndex(rng.next(), constW, rowStart[i + 1] - e0, e0)];
      out[a + t] = i;
    }
    return;
  }
  if (scratch.length < f.maxDeg) scratch = new Float64Array(f.maxDeg);
  const p = scratch;
  // The current state lives in a local: the next row's loads depend on it, not on a store to `out`.
  let i = out[a];
  for (let t = 1; t < T; t++) {
    const e0 = rowStart[i];
    const K = rowStart[i + 1] - e0;
    const po = (a + t) * stride;
    if (D === 6 && K >= 2 && K <= 3) {
      // The loop topology's rows (stay, next[, back]) with the project's 6 features, in locals: the
      // same additions in the same order as the general loop below.
      const f1 = phi[po + 1];
      const f2 = phi[po + 2];
      const f3 = phi[po + 3];
      const f4 = phi[po + 4];
      const f5 = phi[po + 5];
      const wo = e0 * 6;
      let v0 = W[wo];
      v0 += W[wo + 1] * f1;
      v0 += W[wo + 2] * f2;
      v0 += W[wo + 3] * f3;
      v0 += W[wo + 4] * f4;
      v0 += W[wo + 5] * f5;
      let v1 = W[wo + 6];
      v1 += W[wo + 7] * f1;
      v1 += W[wo + 8] * f2;
      v1 += W[wo + 9] * f3;
      v1 += W[wo + 10] * f4;
      v1 += W[wo + 11] * f5;
      if (K === 2) {
        i = target[e0 + softmaxDraw2(v0, v1, rng.next())];
        out[a + t] = i;
        continue;
      }
      let v2 = W[wo + 12];
      v2 += W[wo + 13] * f1;
      v2 += W[wo + 14] * f2;
      v2 += W[wo + 15] * f3;
      v2 += W[wo + 16] * f4;
      v2 += W[wo + 17] * f5;
      i = target[e0 + softmaxDraw3(v0, v1, v2, rng.next())];
      out[a + t] = i;
      continue;
    }
    for (let k = 0; k < K; k++) {
      const wo = (e0 + k) * D;
      let v = W[wo];
      for (let d = 1; d < D; d++) v += W[wo + d] * phi[po + d];
      p[k] = v;
    }
    i = target[e0 + softmaxDraw(p, K, rng.next())];
    out[a + t] = i;
  }
}

/**
 * Several independent chains stepped together (frame by frame, each chain with its own Rng): each
 * chain's steps wait on its previous draw, so interleaving the chains gives the processor independent
 * work while one of them waits. The same draws and arithmetic as sampleChainInto per chain.
 */
interface ChainGroup {
  C: number;
  /** [states (C); per chain the index in I of its row starts (C); row starts (global edge ids); targets]. */
  I: Int32Array;
  tgtAt: number;
  /** TPLHMM weights, 6 per edge (edge e at 6e); empty unless `loop6`. */
  W: Float64Array;
  /** Every chain a TPLHMM with 6 features and rows of 2 or 3 successors. */
  loop6: boolean;
  /** Every chain an LHMM with rows of at most 3 successors; constant rows in constW (edge e at e). */
  const3: boolean;
  constW: Float64Array;
}

const groupCache = new WeakMap<readonly SamplerChain[], ChainGroup>();

function chainGroup(chains: readonly SamplerChain[]): ChainGroup {
  let g = groupCache.get(chains);
  if (g) return g;
  const C = chains.length;
  let rows = 0;
  let edges = 0;
  for (const ch of chains) {
    rows += ch.N + 1;
    edges += ch.target.length;
  }
  const tgtAt = 2 * C + rows;
  const I = new Int32Array(tgtAt + edges);
  let loop6 = C > 0;
  let const3 = C > 0;
  for (const ch of chains) {
    if (!ch.W || ch.D !== 6) loop6 = false;
    if (ch.W) const3 = false;
    for (let i = 0; i < ch.N; i++) {
      const k = ch.rowStart[i + 1] - ch.rowStart[i];
      if (k < 2 || k > 3) loop6 = false;
      if (k < 1 || k > 3) const3 = false;
    }
  }
  const W = new Float64Array(loop6 ? 6 * edges : 0);
  const constW = new Float64Array(const3 ? edges : 0);
  let r = 2 * C;
  let e = 0;
  for (let c = 0; c < C; c++) {
    const ch = chains[c];
    I[C + c] = r;
    for (let i = 0; i <= ch.N; i++) I[r + i] = ch.rowStart[i] + e;
    r += ch.N + 1;
    I.set(ch.target, tgtAt + e);
    if (loop6) W.set(ch.W!, 6 * e);
    if (const3) constW.set(ch.constW, e);
    e += ch.target.length;
  }
  g = { C, I, tgtAt, W, loop6, const3, constW };
  groupCache.set(chains, g);
  return g;
}

/**
 * sampleChainInto(chains[c], phi, stride, T, rngs[c], init?.[c] ?? null, out[c], a) for every c, the
 * chains stepped together. `chains` should be a cached array (samplerChains) so that its packed tables
 * are built once.
 */
export function sampleChainsInto(
  chains: readonly SamplerChain[],
  phi: Float64Array | null,
  stride: number,
  T: number,
  rngs: readonly Rng[],
  init: ArrayLike<number> | null,
  out: readonly Int32Array[],
  a: number,
): void {
  if (T === 0) return;
  const g = chainGroup(chains);
  const C = g.C;
  const useW = g.loop6 && phi !== null && stride >= 6;
  if (!useW && !g.const3) {
    for (let c = 0; c < C; c++)
      sampleChainInto(chains[c], phi, stride, T, rngs[c], init ? init[c] : null, out[c], a);
    return;
  }
  const I = g.I;
  for (let c = 0; c < C; c++) {
    const j = init ? init[c] : rngs[c].categorical(chains[c].pi);
    I[c] = j;
    out[c][a] = j;
  }
  if (useW) {
    if (!chainsKernel(g, phi!, stride, T, rngs, out, a)) group6(g, phi!, stride, T, rngs, out, a);
  } else groupConst(g, T, rngs, out, a);
}

/** TPLHMM chains with 6 features and loop rows: sampleChainInto's loop-row arithmetic. */
function group6(
  g: ChainGroup,
  phi: Float64Array,
  stride: number,
  T: number,
  rngs: readonly Rng[],
  out: readonly Int32Array[],
  a: number,
): void {
  const { C, I, W, tgtAt } = g;
  for (let t = 1; t < T; t++) {
    const po = (a + t) * stride;
    const f1 = phi[po + 1];
    const f2 = phi[po + 2];
    const f3 = phi[po + 3];
    const f4 = phi[po + 4];
    const f5 = phi[po + 5];
    for (let c = 0; c < C; c++) {
      const r = I[C + c] + I[c];
      const e0 = I[r];
      const wo = e0 * 6;
      let v0 = W[wo];
      v0 += W[wo + 1] * f1;
      v0 += W[wo + 2] * f2;
      v0 += W[wo + 3] * f3;
      v0 += W[wo + 4] * f4;
      v0 += W[wo + 5] * f5;
      let v1 = W[wo + 6];
      v1 += W[wo + 7] * f1;
      v1 += W[wo + 8] * f2;
      v1 += W[wo + 9] * f3;
      v1 += W[wo + 10] * f4;
      v1 += W[wo + 11] * f5;
      // A two-way row as a three-way one with v2 = -Infinity (weight 0): softmaxDraw2's index.
      let v2 = Number.NEGATIVE_INFINITY;
      if (I[r + 1] - e0 === 3) {
        v2 = W[wo + 12];
        v2 += W[wo + 13] * f1;
        v2 += W[wo + 14] * f2;
        v2 += W[wo + 15] * f3;
        v2 += W[wo + 16] * f4;
        v2 += W[wo + 17] * f5;
      }
      const j = I[tgtAt + e0 + softmaxDraw3(v0, v1, v2, rngs[c].next())];
      I[c] = j;
      out[c][a + t] = j;
    }
  }
}

/** LHMM chains (constant rows of at most 3 successors): categoricalIndex's arithmetic written out. */
function groupConst(
  g: ChainGroup,
  T: number,
  rngs: readonly Rng[],
  out: readonly Int32Array[],
  a: number,
): void {
  const { C, I, constW, tgtAt } = g;
  for (let t = 1; t < T; t++) {
    for (let c = 0; c < C; c++) {
      const r = I[C + c] + I[c];
      const e0 = I[r];
      const K = I[r + 1] - e0;
      const u = rngs[c].next();
      let k: number;
      if (K === 1) k = 0;
      else {
        const w0 = constW[e0];
        const w1 = constW[e0 + 1];
        const w2 = K === 3 ? constW[e0 + 2] : 0;
        let total = 0;
        total += w0;
        total += w1;
        if (K === 3) total += w2;
        k = drawIndex(u * total, w0, w1, w2, K);
      }
      const j = I[tgtAt + e0 + k];
      I[c] = j;
      out[c][a + t] = j;
    }
  }
}

/** categoricalIndex's subtraction from r = u * total over 2 or 3 weights (the last positive if none < 0). */
function drawIndex(r: number, w0: number, w1: number, w2: number, K: number): number {
  r -= w0;
  if (r < 0) return 0;
  r -= w1;
  if (r < 0) return 1;
  if (K === 3) {
    r -= w2;
    if (r < 0) return 2;
    if (w2 > 0) return 2;
  }
  if (w1 > 0) return 1;
  if (w0 > 0) return 0;
  return K - 1;
}

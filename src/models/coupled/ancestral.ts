/**
 * Ancestral sampling of the joint state path (algorithms.md 3.3, "Synthesis needs no inference"):
 * at each frame every chain draws s^c_t from its softmax given S_{t-1} and phi_t. O(C^2 N) per frame.
 *
 * Speed (synthesis of 60 s = 7500 frames x 6 chains in a few ms): the parents' U tables of each chain are
 * concatenated into one Float64Array once per structure (WeakMap cache), so a logit is the feature dot
 * product plus C - 1 loads at offsets computed once per chain and frame; S_{t-1} lives in a small Int32Array;
 * phi is read from one flat row-major array; nothing is allocated per frame. The arithmetic (its order
 * included) is the plain formula's, so a seed gives bit for bit the path of the straightforward sampler.
 */
import type { Rng } from '../../core/prng.ts';
import type { CoupledStructure } from './structure.ts';

/** Per-chain tables for the sampler, built once per CoupledStructure. */
interface SamplerChain {
  N: number;
  D: number;
  off: Int32Array;
  tgt: Int32Array;
  W: Float64Array;
  pi: Float64Array;
  /** Parents d != c in ascending order. */
  par: Int32Array;
  /** U[c][par[q]] concatenated: Ucat[uOff[q] + s_d * N + j]. */
  Ucat: Float64Array;
  uOff: Int32Array;
}

export interface AncestralSampler {
  C: number;
  maxDeg: number;
  chains: SamplerChain[];
}

const samplerCache = new WeakMap<CoupledStructure, AncestralSampler>();

/** The sampler tables of a structure (cached; rebuilt only for a new structure object). */
export function ancestralSampler(m: CoupledStructure): AncestralSampler {
  let s = samplerCache.get(m);
  if (s) return s;
  const C = m.C;
  const chains: SamplerChain[] = m.chains.map((ch, c) => {
    const par: number[] = [];
    for (let d = 0; d < C; d++) if (d !== c) par.push(d);
    const uOff = new Int32Array(par.length + 1);
    for (let q = 0; q < par.length; q++) uOff[q + 1] = uOff[q] + m.chains[par[q]].N * ch.N;
    const Ucat = new Float64Array(uOff[par.length]);
    for (let q = 0; q < par.length; q++) Ucat.set(m.U[c][par[q]]!, uOff[q]);
    return {
      N: ch.N,
      D: ch.D,
      off: ch.off,
      tgt: ch.tgt,
      W: ch.W,
      pi: ch.pi,
      par: Int32Array.from(par),
      Ucat,
      uOff,
    };
  });
  s = { C, maxDeg: Math.max(...m.chains.map((ch) => ch.maxDeg)), chains };
  samplerCache.set(m, s);
  return s;
}

/** Scratch buffers reused across calls (the sampler is synchronous, so one set per realm is enough). */
let scratchLogit = new Float64Array(8);
let scratchPrev = new Int32Array(8);
let scratchBase = new Int32Array(8);

/**
 * The sampler's core: draws T frames into out[c][outOffset + t]. phi (or null = bias only) is row-major
 * with `stride` values per frame, frame t of the path at phi[(phiFrame + t) * stride]; chain c reads its
 * first D_c values of a row. `init` fixes S_0, otherwise s^c_0 ~ pi_c. Chains draw in index order with one
 * rng.next() each per frame (and each for S_0 when drawn), so a seed gives one path.
 */
export function ancestralPathInto(
  s: AncestralSampler,
  phi: Float64Array | null,
  phiFrame: number,
  stride: number,
  T: number,
  rng: Rng,
  init: ArrayLike<number> | null | undefined,
  out: Int32Array[],
  outOffset: number,
): void {
  if (T <= 0) return;
  const C = s.C;
  if (scratchLogit.length < s.maxDeg) scratchLogit = new Float64Array(s.maxDeg);
  if (scratchPrev.length < 2 * C) scratchPrev = new Int32Array(2 * C);
  if (scratchBase.length < C) scratchBase = new Int32Array(C);
  const logit = scratchLogit;
  const base = scratchBase;
  // prev = S_{t-1} in scratchPrev[0..C), cur = S_t in scratchPrev[C..2C).
  let prevAt = 0;
  let curAt = C;
  const st = scratchPrev;
  for (let c = 0; c < C; c++) {
    const ch = s.chains[c];
    let j = 0;
    if (init) j = init[c];
    else {
      const pi = ch.pi;
      let r = rng.next();
      for (; j < ch.N - 1; j++) {
        r -= pi[j];
        if (r < 0) break;
      }
    }
    st[c] = j;
    out[c][outOffset] = j;
  }
  for (let t = 1; t < T; t++) {
    const po = phi ? (phiFrame + t) * stride : -1;
    for (let c = 0; c < C; c++) {
      const ch = s.chains[c];
      const N = ch.N;
      const D = ch.D;
      const W = ch.W;
      const tgt = ch.tgt;
      const Ucat = ch.Ucat;
      const par = ch.par;
      const uOff = ch.uOff;
      const nPar = par.length;
      for (let q = 0; q < nPar; q++) base[q] = uOff[q] + st[prevAt + par[q]] * N;
      const b0 = base[0];
      const b1 = base[1];
      const b2 = base[2];
      const b3 = base[3];
      const b4 = base[4];
      const i = st[prevAt + c];
      const e0 = ch.off[i];
      const deg = ch.off[i + 1] - e0;
      let mx = Number.NEGATIVE_INFINITY;
      for (let k = 0; k < deg; k++) {
        const e = e0 + k;
        const wo = e * D;
        let v = W[wo];
        // Unrolled for the project's shape (6 features, 6 streams): the same additions in the same order.
        if (po >= 0) {
          if (D === 6) {
            v += W[wo + 1] * phi![po + 1];
            v += W[wo + 2] * phi![po + 2];
            v += W[wo + 3] * phi![po + 3];
            v += W[wo + 4] * phi![po + 4];
            v += W[wo + 5] * phi![po + 5];
          } else for (let f = 1; f < D; f++) v += W[wo + f] * phi![po + f];
        }
        const j = tgt[e];
        if (nPar === 5) {
          v += Ucat[b0 + j];
          v += Ucat[b1 + j];
          v += Ucat[b2 + j];
          v += Ucat[b3 + j];
          v += Ucat[b4 + j];
        } else for (let q = 0; q < nPar; q++) v += Ucat[base[q] + j];
        logit[k] = v;
        if (v > mx) mx = v;
      }
      // exp(0) is exactly 1: the largest logit needs no Math.exp (the same bits, a third fewer calls).
      let z = 0;
      for (let k = 0; k < deg; k++) {
        const x = logit[k] - mx;
        const w = x === 0 ? 1 : Math.exp(x);
        logit[k] = w;
        z += w;
      }
      let r = rng.next() * z;
      let k = 0;
      for (; k < deg - 1; k++) {
        r -= logit[k];
        if (r < 0) break;
      }
      const j = tgt[e0 + k];
      st[curAt + c] = j;
      out[c][outOffset + t] = j;
    }
    const tmp = prevAt;
    prevAt = curAt;
    curAt = tmp;
  }
}

/**
 * `init` (optional) fixes S_0; otherwise s^c_0 ~ pi_c. Chains draw in index order with one rng.next()
 * each per frame, so a seed gives one path. phi[t] is frame t's feature vector (null = bias only).
 */
export function ancestralPath(
  m: CoupledStructure,
  phi: ArrayLike<number>[] | null,
  T: number,
  rng: Rng,
  init?: ArrayLike<number>,
): Int32Array[] {
  const out = m.chains.map(() => new Int32Array(T));
  if (T <= 0) return out;
  const s = ancestralSampler(m);
  let flat: Float64Array | null = null;
  let stride = 0;
  if (phi) {
    stride = Math.max(...m.chains.map((ch) => ch.D));
    flat = new Float64Array(T * stride);
    for (let t = 0; t < T; t++) {
      const row = phi[t];
      for (let f = 0; f < stride; f++) flat[t * stride + f] = row[f];
    }
  }
  ancestralPathInto(s, flat, 0, stride, T, rng, init, out, 0);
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

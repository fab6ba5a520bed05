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
import { softmaxDraw, softmaxDraw3 } from '../softmax-draw.ts';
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
    const j = init ? init[c] : rng.categorical(s.chains[c].pi);
    st[c] = j;
    out[c][outOffset] = j;
  }
  for (let t = 1; t < T; t++) {
    const po = phi ? (phiFrame + t) * stride : -1;
    const six = phi !== null && stride >= 6;
    const f1 = six ? phi[po + 1] : 0;
    const f2 = six ? phi[po + 2] : 0;
    const f3 = six ? phi[po + 3] : 0;
    const f4 = six ? phi[po + 4] : 0;
    const f5 = six ? phi[po + 5] : 0;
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
      const i = st[prevAt + c];
      const e0 = ch.off[i];
      const deg = ch.off[i + 1] - e0;
      let k: number;
      if (nPar === 5 && D === 6 && deg === 3) {
        // The shipped shape (6 streams, 6 features, a loop row stay/next/back) in locals: the same
        // additions in the same order as the general loop below.
        const b0 = uOff[0] + st[prevAt + par[0]] * N;
        const b1 = uOff[1] + st[prevAt + par[1]] * N;
        const b2 = uOff[2] + st[prevAt + par[2]] * N;
        const b3 = uOff[3] + st[prevAt + par[3]] * N;
        const b4 = uOff[4] + st[prevAt + par[4]] * N;
        const wo = e0 * 6;
        let v0 = W[wo];
        let v1 = W[wo + 6];
        let v2 = W[wo + 12];
        if (po >= 0) {
          v0 += W[wo + 1] * f1;
          v0 += W[wo + 2] * f2;
          v0 += W[wo + 3] * f3;
          v0 += W[wo + 4] * f4;
          v0 += W[wo + 5] * f5;
          v1 += W[wo + 7] * f1;
          v1 += W[wo + 8] * f2;
          v1 += W[wo + 9] * f3;
          v1 += W[wo + 10] * f4;
          v1 += W[wo + 11] * f5;
          v2 += W[wo + 13] * f1;
          v2 += W[wo + 14] * f2;
          v2 += W[wo + 15] * f3;
          v2 += W[wo + 16] * f4;
          v2 += W[wo + 17] * f5;
        }
        const j0 = tgt[e0];
        const j1 = tgt[e0 + 1];
        const j2 = tgt[e0 + 2];
        v0 += Ucat[b0 + j0];
        v0 += Ucat[b1 + j0];
        v0 += Ucat[b2 + j0];
        v0 += Ucat[b3 + j0];
        v0 += Ucat[b4 + j0];
        v1 += Ucat[b0 + j1];
        v1 += Ucat[b1 + j1];
        v1 += Ucat[b2 + j1];
        v1 += Ucat[b3 + j1];
        v1 += Ucat[b4 + j1];
        v2 += Ucat[b0 + j2];
        v2 += Ucat[b1 + j2];
        v2 += Ucat[b2 + j2];
        v2 += Ucat[b3 + j2];
        v2 += Ucat[b4 + j2];
        k = softmaxDraw3(v0, v1, v2, rng.next());
      } else {
        for (let q = 0; q < nPar; q++) base[q] = uOff[q] + st[prevAt + par[q]] * N;
        for (let kk = 0; kk < deg; kk++) {
          const e = e0 + kk;
          const wo = e * D;
          let v = W[wo];
          if (po >= 0) for (let f = 1; f < D; f++) v += W[wo + f] * phi![po + f];
          const j = tgt[e];
          for (let q = 0; q < nPar; q++) v += Ucat[base[q] + j];
          logit[kk] = v;
        }
        k = softmaxDraw(logit, deg, rng.next());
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

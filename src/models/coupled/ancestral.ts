/**
 * Ancestral sampling of the joint state path (algorithms.md 3.3, "Synthesis needs no inference"):
 * at each frame every chain draws s^c_t from its softmax given S_{t-1} and phi_t. O(C^2 N) per frame.
 *
 * Speed (synthesis of 60 s = 7500 frames x 6 chains in a few ms): every chain's tables (row starts,
 * targets, W, the parents' U tables) are concatenated once per structure (WeakMap cache), and for the
 * shipped shape packed into one Int32Array and one Float64Array, so a logit is the feature dot product
 * plus C - 1 loads at offsets computed once per chain and frame, with few arrays live in the loop;
 * S_{t-1} lives in the packed Int32Array; phi is read from one flat row-major array; nothing is
 * allocated per frame. The arithmetic (its order included) is the plain formula's, so a seed gives bit
 * for bit the path of the straightforward sampler.
 */
import type { Rng } from '../../core/prng.ts';
import { softmaxDraw, softmaxDraw3 } from '../softmax-draw.ts';
import { coupledKernel } from '../wasm/sampler-kernels.ts';
import type { CoupledStructure } from './structure.ts';

/**
 * The sampler tables of a structure, every chain's concatenated into flat arrays (global edge ids), so
 * the inner loop reads typed arrays at computed offsets and no per-chain objects.
 */
export interface AncestralSampler {
  C: number;
  maxDeg: number;
  /** States and features per chain. */
  N: Int32Array;
  D: Int32Array;
  /** off[rowBase[c] + i]: the global id of state i's first edge in chain c (off[.. + i + 1]: its end). */
  rowBase: Int32Array;
  off: Int32Array;
  /** Per global edge: its target state (in its chain) and where its D_c weights start in W. */
  tgt: Int32Array;
  wAt: Int32Array;
  W: Float64Array;
  /** Chain c's parents d != c in ascending order, par[c * (C - 1) + q]; U[c][par] starts at uAt[same]. */
  par: Int32Array;
  uAt: Int32Array;
  /** U[c][d] concatenated: U of parent state s_d and child target j at uAt[.] + s_d * N_c + j. */
  Ucat: Float64Array;
  pi: Float64Array[];
  /** 6 chains, 6 features and rows of 2 or 3 successors: the shipped shape, written out in loop6Path. */
  loop6: boolean;
  /**
   * loop6Path's tables packed into one Int32Array and one Float64Array (fewer arrays live in the loop,
   * so fewer registers spilled): I = [S_{t-1} and S_t (12), per chain c at 12 + 12c: N_c, its row
   * starts' index in I, its 5 parents, their U tables' starts in F; the row starts (global edge ids)
   * at offAt; the edges' targets at tgtAt], F = [W (6 per edge, edge e at 6e), Ucat].
   */
  I: Int32Array;
  F: Float64Array;
  offAt: number;
  tgtAt: number;
}

const samplerCache = new WeakMap<CoupledStructure, AncestralSampler>();

/** The sampler tables of a structure (cached; rebuilt only for a new structure object). */
export function ancestralSampler(m: CoupledStructure): AncestralSampler {
  let s = samplerCache.get(m);
  if (s) return s;
  const C = m.C;
  const P = Math.max(C - 1, 0);
  const N = Int32Array.from(m.chains, (ch) => ch.N);
  const D = Int32Array.from(m.chains, (ch) => ch.D);
  const rowBase = new Int32Array(C);
  let rows = 0;
  let edges = 0;
  let weights = 0;
  for (let c = 0; c < C; c++) {
    rowBase[c] = rows;
    rows += N[c] + 1;
    edges += m.chains[c].nnz;
    weights += m.chains[c].nnz * D[c];
  }
  const par = new Int32Array(C * P);
  const uAt = new Int32Array(C * P);
  let uLen = 0;
  for (let c = 0; c < C; c++) {
    let q = 0;
    for (let d = 0; d < C; d++) {
      if (d === c) continue;
      par[c * P + q] = d;
      uAt[c * P + q] = uLen;
      uLen += N[d] * N[c];
      q++;
    }
  }
  const off = new Int32Array(rows);
  const tgt = new Int32Array(edges);
  const wAt = new Int32Array(edges);
  const W = new Float64Array(weights);
  const Ucat = new Float64Array(uLen);
  let loop6 = C === 6;
  let maxDeg = 0;
  let e = 0;
  let w = 0;
  for (let c = 0; c < C; c++) {
    const ch = m.chains[c];
    if (ch.D !== 6) loop6 = false;
    for (let i = 0; i <= ch.N; i++) off[rowBase[c] + i] = ch.off[i] + e;
    for (let i = 0; i < ch.N; i++) {
      const deg = ch.off[i + 1] - ch.off[i];
      if (deg < 2 || deg > 3) loop6 = false;
      if (deg > maxDeg) maxDeg = deg;
    }
    tgt.set(ch.tgt, e);
    W.set(ch.W, w);
    for (let k = 0; k < ch.nnz; k++) wAt[e + k] = w + k * ch.D;
    e += ch.nnz;
    w += ch.nnz * ch.D;
    for (let q = 0; q < P; q++) Ucat.set(m.U[c][par[c * P + q]]!, uAt[c * P + q]);
  }
  const metaAt = 12;
  const offAt = metaAt + 12 * C;
  const tgtAt = offAt + off.length;
  const I = new Int32Array(loop6 ? tgtAt + tgt.length : 0);
  const F = new Float64Array(loop6 ? W.length + Ucat.length : 0);
  if (loop6) {
    F.set(W, 0);
    F.set(Ucat, W.length);
    for (let c = 0; c < C; c++) {
      const at = metaAt + 12 * c;
      I[at] = N[c];
      I[at + 1] = offAt + rowBase[c];
      for (let q = 0; q < 5; q++) {
        I[at + 2 + q] = par[c * 5 + q];
        I[at + 7 + q] = W.length + uAt[c * 5 + q];
      }
    }
    I.set(off, offAt);
    I.set(tgt, tgtAt);
  }
  s = {
    C,
    maxDeg,
    N,
    D,
    rowBase,
    off,
    tgt,
    wAt,
    W,
    par,
    uAt,
    Ucat,
    pi: m.chains.map((ch) => ch.pi),
    loop6,
    I,
    F,
    offAt,
    tgtAt,
  };
  samplerCache.set(m, s);
  return s;
}

/** Scratch buffers reused across calls (the sampler is synchronous, so one set per realm is enough). */
let scratchLogit = new Float64Array(8);
let scratchPrev = new Int32Array(12);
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
  if (scratchPrev.length < 2 * C) scratchPrev = new Int32Array(2 * C);
  // prev = S_{t-1} in st[0..C), cur = S_t in st[C..2C).
  const st = scratchPrev;
  for (let c = 0; c < C; c++) {
    const j = init ? init[c] : rng.categorical(s.pi[c]);
    st[c] = j;
    out[c][outOffset] = j;
  }
  if (s.loop6 && (phi === null || stride >= 6)) {
    if (!coupledKernel(s, st, phi, phiFrame, stride, T, rng, out, outOffset))
      loop6Path(s, phi, phiFrame, stride, T, rng, out, outOffset);
  } else generalPath(s, phi, phiFrame, stride, T, rng, out, outOffset);
}

/**
 * The shipped shape (6 streams, 6 features, loop rows stay/next[/back]) from the packed tables, in
 * locals: the additions of each logit in generalPath's order (bias, features 1..5, then the parents' U
 * in ascending parent order), so the same bits.
 */
function loop6Path(
  s: AncestralSampler,
  phi: Float64Array | null,
  phiFrame: number,
  stride: number,
  T: number,
  rng: Rng,
  out: Int32Array[],
  outOffset: number,
): void {
  const { I, F, tgtAt } = s;
  for (let c = 0; c < 6; c++) I[c] = scratchPrev[c];
  let prevAt = 0;
  let curAt = 6;
  for (let t = 1; t < T; t++) {
    const po = phi ? (phiFrame + t) * stride : 0;
    const f1 = phi ? phi[po + 1] : 0;
    const f2 = phi ? phi[po + 2] : 0;
    const f3 = phi ? phi[po + 3] : 0;
    const f4 = phi ? phi[po + 4] : 0;
    const f5 = phi ? phi[po + 5] : 0;
    for (let c = 0; c < 6; c++) {
      const m = 12 + 12 * c;
      const Nc = I[m];
      const b0 = I[m + 7] + I[prevAt + I[m + 2]] * Nc;
      const b1 = I[m + 8] + I[prevAt + I[m + 3]] * Nc;
      const b2 = I[m + 9] + I[prevAt + I[m + 4]] * Nc;
      const b3 = I[m + 10] + I[prevAt + I[m + 5]] * Nc;
      const b4 = I[m + 11] + I[prevAt + I[m + 6]] * Nc;
      const r = I[m + 1] + I[prevAt + c];
      const e0 = I[r];
      const wo = e0 * 6;
      const j0 = I[tgtAt + e0];
      const j1 = I[tgtAt + e0 + 1];
      let v0 = F[wo];
      let v1 = F[wo + 6];
      if (phi) {
        v0 += F[wo + 1] * f1;
        v0 += F[wo + 2] * f2;
        v0 += F[wo + 3] * f3;
        v0 += F[wo + 4] * f4;
        v0 += F[wo + 5] * f5;
        v1 += F[wo + 7] * f1;
        v1 += F[wo + 8] * f2;
        v1 += F[wo + 9] * f3;
        v1 += F[wo + 10] * f4;
        v1 += F[wo + 11] * f5;
      }
      v0 += F[b0 + j0];
      v0 += F[b1 + j0];
      v0 += F[b2 + j0];
      v0 += F[b3 + j0];
      v0 += F[b4 + j0];
      v1 += F[b0 + j1];
      v1 += F[b1 + j1];
      v1 += F[b2 + j1];
      v1 += F[b3 + j1];
      v1 += F[b4 + j1];
      // A two-way row is drawn as a three-way one with v2 = -Infinity (weight exactly 0): the same
      // index as softmaxDraw2, and one inlined draw in the loop.
      let j2 = -1;
      let v2 = Number.NEGATIVE_INFINITY;
      if (I[r + 1] - e0 === 3) {
        j2 = I[tgtAt + e0 + 2];
        v2 = F[wo + 12];
        if (phi) {
          v2 += F[wo + 13] * f1;
          v2 += F[wo + 14] * f2;
          v2 += F[wo + 15] * f3;
          v2 += F[wo + 16] * f4;
          v2 += F[wo + 17] * f5;
        }
        v2 += F[b0 + j2];
        v2 += F[b1 + j2];
        v2 += F[b2 + j2];
        v2 += F[b3 + j2];
        v2 += F[b4 + j2];
      }
      const k = softmaxDraw3(v0, v1, v2, rng.next());
      const j = k === 0 ? j0 : k === 1 ? j1 : j2;
      I[curAt + c] = j;
      out[c][outOffset + t] = j;
    }
    const tmp = prevAt;
    prevAt = curAt;
    curAt = tmp;
  }
}

/** Any number of chains, features and successors. */
function generalPath(
  s: AncestralSampler,
  phi: Float64Array | null,
  phiFrame: number,
  stride: number,
  T: number,
  rng: Rng,
  out: Int32Array[],
  outOffset: number,
): void {
  const C = s.C;
  const P = Math.max(C - 1, 0);
  const { N, D, rowBase, off, tgt, wAt, W, par, uAt, Ucat } = s;
  if (scratchLogit.length < s.maxDeg) scratchLogit = new Float64Array(s.maxDeg);
  if (scratchBase.length < P) scratchBase = new Int32Array(P);
  const logit = scratchLogit;
  const base = scratchBase;
  const st = scratchPrev;
  let prevAt = 0;
  let curAt = C;
  for (let t = 1; t < T; t++) {
    const po = phi ? (phiFrame + t) * stride : -1;
    for (let c = 0; c < C; c++) {
      const Nc = N[c];
      const Dc = D[c];
      for (let q = 0; q < P; q++) base[q] = uAt[c * P + q] + st[prevAt + par[c * P + q]] * Nc;
      const r = rowBase[c] + st[prevAt + c];
      const e0 = off[r];
      const deg = off[r + 1] - e0;
      for (let kk = 0; kk < deg; kk++) {
        const e = e0 + kk;
        const wo = wAt[e];
        let v = W[wo];
        if (po >= 0) for (let f = 1; f < Dc; f++) v += W[wo + f] * phi![po + f];
        const j = tgt[e];
        for (let q = 0; q < P; q++) v += Ucat[base[q] + j];
        logit[kk] = v;
      }
      const j = tgt[e0 + softmaxDraw(logit, deg, rng.next())];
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

/**
 * The coupled M-step (algorithms.md 3.3 step 3, 3.5): for each chain c, a weighted soft-target
 * multinomial logistic regression over (W^c, U^{c,d}) with one-hot parent features:
 *   minimise  -sum_n sum_k q_nk log p_nk + (lambdaW/2) ||W^c - W^c_0||^2 + (lambdaU/2) sum_d ||U^{c,d}||^2,
 *   p_nk = softmax_k over succ_c(i_n) of W^c_{i_n,k} . phi_n + sum_{d!=c} U^{c,d}[s^d_n, succ_c(i_n)[k]].
 * Gradient: (g_n p_nk - q_nk) x feature, the form of 2.3. Examples are (sequence, frame, previous joint
 * state) keys; identical keys from different Gibbs samples are merged, so their targets become counts.
 * MCEM fills the counts with kept samples / K, exact EM (exact-product.ts) with the joint xi.
 */
import { type CoupledStructure, U_LIMIT, refreshExpU } from './structure.ts';
import { minimizeLbfgs } from './lbfgs.ts';

export interface TransitionExamples {
  C: number;
  n: number;
  /** prev[n*C + c] = s^c_{t-1} of example n. */
  prev: Int16Array;
  /** Feature vectors phi_t, flat [n*D + f] with D = max featureDim (bias-only examples hold [1, 0, ...]). */
  phi: Float64Array;
  D: number;
  /** counts[c][n*maxDeg_c + k] = weight of target succ_c(prev_c)[k]. */
  counts: Float64Array[];
}

export class ExampleBuilder {
  private readonly C: number;
  private readonly strides: number[];
  private readonly J: number;
  private readonly maxDeg: number[];
  private readonly maps = new Map<number, Map<number, number>>();
  private n = 0;
  private prev: Int16Array;
  private phi: Float64Array;
  private readonly D: number;
  private counts: Float64Array[];
  private cap = 1024;

  constructor(m: CoupledStructure) {
    this.C = m.C;
    this.strides = [];
    let J = 1;
    for (const ch of m.chains) {
      this.strides.push(J);
      J *= ch.N;
    }
    this.J = J;
    // Keys t * J + tuple must stay exact doubles for sequences up to 10^6 frames.
    if (J > Number.MAX_SAFE_INTEGER / 1e6)
      throw new RangeError(`joint state space too large for example keys (${J})`);
    this.maxDeg = m.chains.map((ch) => ch.maxDeg);
    this.D = Math.max(...m.chains.map((ch) => ch.D));
    this.prev = new Int16Array(this.cap * this.C);
    this.phi = new Float64Array(this.cap * this.D);
    this.counts = this.maxDeg.map((k) => new Float64Array(this.cap * k));
  }

  private grow(): void {
    this.cap *= 2;
    const prev = new Int16Array(this.cap * this.C);
    prev.set(this.prev);
    this.prev = prev;
    const phi = new Float64Array(this.cap * this.D);
    phi.set(this.phi);
    this.phi = phi;
    this.counts = this.counts.map((a, c) => {
      const b = new Float64Array(this.cap * this.maxDeg[c]);
      b.set(a);
      return b;
    });
  }

  /** Example id for (sequence, frame t, previous joint state read as column t-1 of `states`). */
  example(
    seq: number,
    t: number,
    states: ArrayLike<number>[] | null,
    tuple?: ArrayLike<number>,
    phi?: ArrayLike<number> | null,
  ): number {
    const C = this.C;
    let key = 0;
    for (let c = 0; c < C; c++) key += (states ? states[c][t - 1] : tuple![c]) * this.strides[c];
    key += t * this.J;
    let map = this.maps.get(seq);
    if (!map) {
      map = new Map();
      this.maps.set(seq, map);
    }
    let id = map.get(key);
    if (id === undefined) {
      if (this.n === this.cap) this.grow();
      id = this.n++;
      map.set(key, id);
      for (let c = 0; c < C; c++) this.prev[id * C + c] = states ? states[c][t - 1] : tuple![c];
      const D = this.D;
      this.phi[id * D] = 1;
      if (phi) for (let f = 1; f < D; f++) this.phi[id * D + f] = phi[f];
    }
    return id;
  }

  add(c: number, id: number, k: number, w: number): void {
    this.counts[c][id * this.maxDeg[c] + k] += w;
  }

  /** Add one joint path: every frame t >= 1 adds weight w to each chain's observed move. */
  addPath(
    m: CoupledStructure,
    seq: number,
    states: Int16Array[],
    phi: ArrayLike<number>[] | null,
    w: number,
  ): void {
    const T = states[0].length;
    for (let t = 1; t < T; t++) {
      const id = this.example(seq, t, states, undefined, phi ? phi[t] : null);
      for (let c = 0; c < this.C; c++) {
        const ch = m.chains[c];
        const i = states[c][t - 1];
        const j = states[c][t];
        for (let e = ch.off[i]; e < ch.off[i + 1]; e++)
          if (ch.tgt[e] === j) {
            this.add(c, id, e - ch.off[i], w);
            break;
          }
      }
    }
  }

  build(): TransitionExamples {
    return {
      C: this.C,
      n: this.n,
      prev: this.prev.subarray(0, this.n * this.C),
      phi: this.phi.subarray(0, this.n * this.D),
      D: this.D,
      counts: this.counts.map((a, c) => a.subarray(0, this.n * this.maxDeg[c])),
    };
  }
}

export interface MStepOptions {
  /** Ridge towards W0 (the TPLHMM weights): one value, or per chain one per W entry (flat like W0). */
  lambdaW: number | readonly Float64Array[];
  /** Ridge on U. */
  lambdaU: number;
  /** W0 per chain, flat like ChainStructure.W. */
  W0: Float64Array[];
  /** Keep U at its value (the U = 0 sanity run of 3.6 item 3). */
  fixU?: boolean;
  maxIter?: number;
}

/** Parameter vector of chain c: W (nnz*D) then U[c][d] (N_d*N_c) for each d != c in order. */
export function packChain(m: CoupledStructure, c: number, fixU: boolean): Float64Array {
  const ch = m.chains[c];
  let size = ch.nnz * ch.D;
  if (!fixU) for (let d = 0; d < m.C; d++) if (d !== c) size += m.chains[d].N * ch.N;
  const x = new Float64Array(size);
  x.set(ch.W);
  let o = ch.nnz * ch.D;
  if (!fixU)
    for (let d = 0; d < m.C; d++) {
      if (d === c) continue;
      x.set(m.U[c][d]!, o);
      o += m.U[c][d]!.length;
    }
  return x;
}

function unpackChain(m: CoupledStructure, c: number, x: Float64Array, fixU: boolean): void {
  const ch = m.chains[c];
  ch.W.set(x.subarray(0, ch.nnz * ch.D));
  let o = ch.nnz * ch.D;
  if (!fixU)
    for (let d = 0; d < m.C; d++) {
      if (d === c) continue;
      const u = m.U[c][d]!;
      for (let q = 0; q < u.length; q++) u[q] = Math.max(-U_LIMIT, Math.min(U_LIMIT, x[o + q]));
      o += u.length;
    }
}

/** What chain c's objective needs from the examples, precomputed once per M-step. */
interface ChainData {
  /** Examples with positive weight for chain c. */
  idx: Int32Array;
  g: Float64Array;
  /** Offsets of the parents' U entries inside the parameter vector: par[n*(C-1) + q] + target. */
  par: Int32Array;
  size: number;
  uOff: Int32Array;
}

const chainDataCache = new WeakMap<TransitionExamples, (ChainData | undefined)[]>();

function chainData(m: CoupledStructure, c: number, ex: TransitionExamples): ChainData {
  let list = chainDataCache.get(ex);
  if (!list) {
    list = [];
    chainDataCache.set(ex, list);
  }
  const hit = list[c];
  if (hit) return hit;
  const C = m.C;
  const ch = m.chains[c];
  const { N, D, off, nnz, maxDeg } = ch;
  let size = nnz * D;
  const uOff = new Int32Array(C);
  for (let d = 0; d < C; d++) {
    if (d === c) continue;
    uOff[d] = size;
    size += m.chains[d].N * N;
  }
  const counts = ex.counts[c];
  const keep: number[] = [];
  const gs: number[] = [];
  for (let n = 0; n < ex.n; n++) {
    const i = ex.prev[n * C + c];
    let g = 0;
    for (let k = 0; k < off[i + 1] - off[i]; k++) g += counts[n * maxDeg + k];
    if (g > 0) {
      keep.push(n);
      gs.push(g);
    }
  }
  const idx = Int32Array.from(keep);
  const par = new Int32Array(idx.length * (C - 1));
  for (let q = 0; q < idx.length; q++) {
    let np = 0;
    for (let d = 0; d < C; d++) if (d !== c) par[q * (C - 1) + np++] = uOff[d] + ex.prev[idx[q] * C + d] * N;
  }
  const data = { idx, g: Float64Array.from(gs), par, size, uOff };
  list[c] = data;
  return data;
}

/** Penalised negative expected log-likelihood of chain c's transitions and its gradient. */
export function chainObjective(
  m: CoupledStructure,
  c: number,
  ex: TransitionExamples,
  x: Float64Array,
  grad: Float64Array,
  opts: MStepOptions,
): number {
  const C = m.C;
  const ch = m.chains[c];
  const { D, off, tgt, nnz, maxDeg } = ch;
  const fixU = opts.fixU === true;
  const data = chainData(m, c, ex);
  const { idx, par, size, uOff } = data;
  const gw = data.g;
  // One vector [W | U[c][d] for d != c] whatever fixU is, so the inner loop has no branches.
  const nW = nnz * D;
  const full = fixU ? new Float64Array(size) : x;
  const gFull = fixU ? new Float64Array(size) : grad;
  if (fixU) {
    full.set(x.subarray(0, nW));
    for (let d = 0; d < C; d++) if (d !== c) full.set(m.U[c][d]!, uOff[d]);
  }
  gFull.fill(0);
  const np = C - 1;
  const logit = new Float64Array(maxDeg);
  const p = new Float64Array(maxDeg);
  const counts = ex.counts[c];
  const ph = ex.phi;
  const exD = ex.D;
  const prev = ex.prev;
  let f = 0;
  for (let q0 = 0; q0 < idx.length; q0++) {
    const n = idx[q0];
    const cn = n * maxDeg;
    const i = prev[n * C + c];
    const e0 = off[i];
    const deg = off[i + 1] - e0;
    const g = gw[q0];
    const pb = n * exD;
    const pp = q0 * np;
    let mx = Number.NEGATIVE_INFINITY;
    for (let k = 0; k < deg; k++) {
      const e = e0 + k;
      let v = full[e * D];
      for (let q = 1; q < D; q++) v += full[e * D + q] * ph[pb + q];
      const j = tgt[e];
      for (let q = 0; q < np; q++) v += full[par[pp + q] + j];
      logit[k] = v;
      if (v > mx) mx = v;
    }
    let z = 0;
    for (let k = 0; k < deg; k++) {
      p[k] = Math.exp(logit[k] - mx);
      z += p[k];
    }
    const lz = mx + Math.log(z);
    const gz = g / z;
    for (let k = 0; k < deg; k++) {
      const q = counts[cn + k];
      if (q > 0) f -= q * (logit[k] - lz);
      const r = gz * p[k] - q;
      const e = e0 + k;
      gFull[e * D] += r;
      for (let qq = 1; qq < D; qq++) gFull[e * D + qq] += r * ph[pb + qq];
      const j = tgt[e];
      for (let qq = 0; qq < np; qq++) gFull[par[pp + qq] + j] += r;
    }
  }
  if (fixU) {
    grad.fill(0);
    grad.set(gFull.subarray(0, nW));
  }
  const W0 = opts.W0[c];
  const lw = typeof opts.lambdaW === 'number' ? null : opts.lambdaW[c];
  const lw0 = typeof opts.lambdaW === 'number' ? opts.lambdaW : 0;
  for (let q = 0; q < nnz * D; q++) {
    const dw = x[q] - W0[q];
    const l = lw ? lw[q] : lw0;
    f += 0.5 * l * dw * dw;
    grad[q] += l * dw;
  }
  if (!fixU)
    for (let q = nnz * D; q < x.length; q++) {
      f += 0.5 * opts.lambdaU * x[q] * x[q];
      grad[q] += opts.lambdaU * x[q];
    }
  return f;
}

export interface MStepResult {
  /** Penalised objective (minimised) before and after, summed over chains. */
  before: number;
  after: number;
  iterations: number;
}

/** Run the M-step for every chain in place (W, U, eU updated). */
export function mStep(m: CoupledStructure, ex: TransitionExamples, opts: MStepOptions): MStepResult {
  let before = 0;
  let after = 0;
  let iterations = 0;
  const fixU = opts.fixU === true;
  for (let c = 0; c < m.C; c++) {
    const x0 = packChain(m, c, fixU);
    const res = minimizeLbfgs((x, g) => chainObjective(m, c, ex, x, g, opts), x0, {
      maxIter: opts.maxIter ?? 20,
      gtol: 1e-5,
      ftol: 1e-10,
    });
    unpackChain(m, c, res.x, fixU);
    before += res.f0;
    after += res.f;
    iterations += res.iterations;
  }
  refreshExpU(m);
  return { before, after, iterations };
}

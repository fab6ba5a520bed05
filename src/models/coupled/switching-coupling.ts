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
import { GibbsKernel, loopFiveKernel } from '../wasm-train/coupling-kernels.ts';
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

/** A growable typed array (doubling). */
class Grow<A extends Float64Array | Int32Array> {
  n = 0;
  constructor(
    public a: A,
    private readonly make: (n: number) => A,
  ) {}

  reserve(k: number): void {
    if (this.n + k <= this.a.length) return;
    let len = this.a.length * 2;
    while (len < this.n + k) len *= 2;
    const b = this.make(len);
    b.set(this.a.subarray(0, this.n));
    this.a = b;
  }

  view(): A {
    return this.a.subarray(0, this.n) as A;
  }
}

const f64 = (n: number) => new Float64Array(n);
const i32 = (n: number) => new Int32Array(n);

/** The M-step examples of one chain: one per kept sample and frame whose source state has >= 2 moves. */
class ChainExamples {
  /** Base logits (own chain, log eW) per successor, padded to maxDeg. */
  readonly base = new Grow(f64(1024), f64);
  /** Parent states, C per example (own chain's slot unused). */
  readonly parents = new Grow(i32(1024), i32);
  /** First edge of the source row, out-degree, chosen successor. */
  readonly row = new Grow(i32(256), i32);
  readonly deg = new Grow(i32(256), i32);
  readonly chosen = new Grow(i32(256), i32);
  /** The first earlier example identical to this one (same sequence, frame, source, parents, move), or -1. */
  readonly same = new Grow(i32(256), i32);
}

/**
 * The Gibbs E-step over a contiguous range of the training sequences (all of them, or one thread's share):
 * each sequence's frames, its joint path carried across iterations and its random stream, which depends on
 * the sequence's index only (Rng.fork), so splitting the sequences changes nothing.
 */
export class CouplingShard {
  private readonly m: CoupledStructure;
  private readonly frames: SequenceFrames[];
  private readonly states: Int16Array[][];
  private readonly ws: ReturnType<typeof makeWorkspace>;
  private readonly order: Int32Array;
  private readonly rng: Rng;
  /** The E-step in WebAssembly (the same paths), or null: the JS loops. */
  private readonly kernel: GibbsKernel | null;

  /** seqs are the sequences first, first + 1, ... of the whole training set. */
  constructor(
    chainsByGroup: readonly TplhmmParams[][],
    seqs: readonly SwitchingCoupledSequence[],
    private readonly first: number,
    seed: number,
  ) {
    this.rng = couplingRng(seed);
    this.m = compileCoupled(initCoupled(chainsByGroup[0] as TplhmmParams[]));
    const byGroup = chainsByGroup.map((chains) => chains.map((ch, c) => compileChain(ch, `.chains[${c}]`)));
    this.frames = seqs.map((s) => switchingFrames(this.m, byGroup, s));
    this.order = new Int32Array(this.m.C);
    this.kernel = GibbsKernel.open(this.m, this.frames);
    if (this.kernel) {
      this.ws = makeWorkspace(this.m, 1);
      for (let r = 0; r < this.frames.length; r++) this.kernel.initial(r, this.rng.fork(`init:${first + r}`));
      this.states = [];
      return;
    }
    this.ws = makeWorkspace(this.m, Math.max(1, ...this.frames.map((f) => f.T)));
    this.states = this.frames.map((f, r) =>
      initialPaths(this.m, f, this.rng.fork(`init:${first + r}`), this.ws),
    );
  }

  /** Frees the kernel's copy of the sequences (the JS path holds nothing outside the heap). */
  close(): void {
    this.kernel?.close();
  }

  /**
   * Iteration `it` under the coupling U (CoupledStructure layout, already clamped): burn-in or between
   * sweeps, then `keep` kept sweeps whose moves are the M-step examples, per chain in sequence order.
   */
  estep(it: number, U: readonly (Float64Array | null)[][], o: CouplingSweeps): CouplingExamples[] {
    const { m } = this;
    for (let c = 0; c < m.C; c++) for (let d = 0; d < m.C; d++) if (d !== c) m.U[c][d]!.set(U[c][d]!);
    refreshExpU(m);
    const { kernel } = this;
    kernel?.setCoupling();
    const ex = m.chains.map(() => new ChainExamples());
    for (let r = 0; r < this.frames.length; r++) {
      const seq = this.frames[r];
      const srng = this.rng.fork(`it:${it}:${this.first + r}`);
      // Views of the kernel's paths stay valid: nothing allocates in its memory during the loop.
      const st = kernel ? kernel.states(r) : this.states[r];
      const sweep = kernel
        ? () => kernel.sweep(r, srng, this.order)
        : () => gibbsSweep(m, seq, st, srng, this.ws, this.order);
      for (let s = 0; s < (it === 0 ? o.burnIn : o.sweeps); s++) sweep();
      // Per chain and kept sample, the index of its example at each frame (-1: none), to find repeats.
      const at = m.chains.map(() => Array.from({ length: o.keep }, () => new Int32Array(seq.T)));
      for (let q = 0; q < o.keep; q++) {
        sweep();
        for (let c = 0; c < m.C; c++) collect(m, seq, st, c, ex[c], at[c].slice(0, q), at[c][q]);
      }
    }
    return ex.map(examplesOf);
  }
}

const couplingRng = (seed: number) => new Rng(seed).fork('switching-coupling');

export interface CouplingSweeps {
  burnIn: number;
  sweeps: number;
  keep: number;
}

/** Examples of consecutive shards (in sequence order) as one set, per chain. */
export function concatExamples(parts: readonly CouplingExamples[]): CouplingExamples {
  const cat = <A extends Float64Array | Int32Array>(xs: A[], make: (n: number) => A): A => {
    const out = make(xs.reduce((a, x) => a + x.length, 0));
    let o = 0;
    for (const x of xs) {
      out.set(x, o);
      o += x.length;
    }
    return out;
  };
  if (parts.length === 1) return parts[0];
  return {
    n: parts.reduce((a, p) => a + p.n, 0),
    base: cat(
      parts.map((p) => p.base),
      f64,
    ),
    parents: cat(
      parts.map((p) => p.parents),
      i32,
    ),
    row: cat(
      parts.map((p) => p.row),
      i32,
    ),
    deg: cat(
      parts.map((p) => p.deg),
      i32,
    ),
    chosen: cat(
      parts.map((p) => p.chosen),
      i32,
    ),
    same: (() => {
      // Indices into each part, shifted to the concatenation.
      const out = i32(parts.reduce((a, p) => a + p.n, 0));
      let o = 0;
      for (const p of parts) {
        for (let e = 0; e < p.n; e++) out[o + e] = p.same[e] >= 0 ? p.same[e] + o : -1;
        o += p.n;
      }
      return out;
    })(),
  };
}

/**
 * What the coupling's training asks its driver for: one iteration's E-step under U (the examples of every
 * sequence, per chain, in sequence order: CouplingShard.estep over all sequences, or over consecutive
 * shards concatenated), or the per-chain M-steps (pure functions, mStepU; results in chain order).
 */
export type CouplingRequest =
  | { kind: 'estep'; it: number; U: (Float64Array | null)[][]; sweeps: CouplingSweeps }
  | { kind: 'mstep'; inputs: CouplingMStepInput[] };
export type CouplingMStepResult = ReturnType<typeof mStepU>;
type CouplingResult = { U: CtplhmmParams['U']; history: number[] };
type CouplingReply = CouplingExamples[] | CouplingMStepResult[];

/**
 * Learns the shared coupling U. chainsByGroup[g][c] are the generators' TPLHMM chains (same topology in every
 * group, emissions scaled by each generator's gain, switching-chains.ts). Returns U in CtplhmmParams layout.
 */
export function trainSwitchingCoupling(
  chainsByGroup: readonly TplhmmParams[][],
  seqs: readonly SwitchingCoupledSequence[],
  options: SwitchingCouplingOptions = {},
): CouplingResult {
  const shard = new CouplingShard(chainsByGroup, seqs, 0, options.seed ?? 1);
  try {
    const steps = switchingCouplingSteps(chainsByGroup, options);
    for (let r = steps.next(); ; ) {
      if (r.done) return r.value;
      const q = r.value;
      r = steps.next(q.kind === 'estep' ? shard.estep(q.it, q.U, q.sweeps) : q.inputs.map(mStepU));
    }
  } finally {
    shard.close();
  }
}

/**
 * trainSwitchingCoupling as steps for a driver that runs the E-step (on CouplingShards over the training
 * sequences, seeded with options.seed) and the M-steps wherever it likes.
 */
export function* switchingCouplingSteps(
  chainsByGroup: readonly TplhmmParams[][],
  options: SwitchingCouplingOptions = {},
): Generator<CouplingRequest, CouplingResult, CouplingReply> {
  const iterations = options.iterations ?? 8;
  const sweeps: CouplingSweeps = {
    burnIn: options.burnIn ?? 10,
    sweeps: options.sweeps ?? 2,
    keep: options.keep ?? 3,
  };
  const lambdaU = options.lambdaU ?? 10;
  const m = compileCoupled(initCoupled(chainsByGroup[0] as TplhmmParams[]));
  const C = m.C;
  const history: number[] = [];
  for (let it = 0; it < iterations; it++) {
    const ex = (yield { kind: 'estep', it, U: m.U, sweeps }) as CouplingExamples[];
    const results = (yield {
      kind: 'mstep',
      inputs: m.chains.map((_, c) => mStepInput(m, c, ex[c], lambdaU / sweeps.keep)),
    }) as CouplingMStepResult[];
    let objective = 0;
    for (let c = 0; c < C; c++) {
      const res = results[c];
      for (let d = 0; d < C; d++) if (d !== c) m.U[c][d]!.set(res.U[d]!);
      objective += res.objective;
    }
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

/**
 * Appends chain c's examples of one kept sample; `here[t]` records the example of frame t (-1: none) and
 * an example equal to that of an earlier sample at the same frame (`earlier`) is marked `same`. At one
 * frame the source row fixes the base logits, so equal source, parents and move mean an equal example.
 */
function collect(
  m: CoupledStructure,
  seq: SequenceFrames,
  st: Int16Array[],
  c: number,
  ex: ChainExamples,
  earlier: readonly Int32Array[],
  here: Int32Array,
): void {
  const ch = m.chains[c];
  const { nnz, off, tgt, maxDeg } = ch;
  const C = m.C;
  const eW = seq.frames[c].eW;
  const s = st[c];
  const T = seq.T;
  ex.base.reserve(T * maxDeg);
  ex.parents.reserve(T * C);
  ex.row.reserve(T);
  ex.deg.reserve(T);
  ex.chosen.reserve(T);
  ex.same.reserve(T);
  const base = ex.base.a;
  const parents = ex.parents.a;
  const rowOf = ex.row.a;
  const chosenOf = ex.chosen.a;
  const sameOf = ex.same.a;
  here[0] = -1;
  for (let t = 1; t < T; t++) {
    const i = s[t - 1];
    const deg = off[i + 1] - off[i];
    if (deg < 2) {
      here[t] = -1;
      continue;
    }
    let chosen = 0;
    let b = ex.base.n;
    for (let k = 0; k < deg; k++) {
      base[b++] = Math.log(eW[t * nnz + off[i] + k]);
      if (tgt[off[i] + k] === s[t]) chosen = k;
    }
    for (let k = deg; k < maxDeg; k++) base[b++] = 0;
    ex.base.n = b;
    const e = ex.row.n;
    const pe = ex.parents.n;
    for (let d = 0; d < C; d++) parents[ex.parents.n++] = st[d][t - 1];
    rowOf[ex.row.n++] = off[i];
    ex.deg.a[ex.deg.n++] = deg;
    chosenOf[ex.chosen.n++] = chosen;
    let same = -1;
    for (const prev of earlier) {
      const p = prev[t];
      if (p < 0 || rowOf[p] !== off[i] || chosenOf[p] !== chosen) continue;
      let d = 0;
      while (d < C && parents[p * C + d] === parents[pe + d]) d++;
      if (d === C) {
        same = sameOf[p] >= 0 ? sameOf[p] : p;
        break;
      }
    }
    sameOf[ex.same.n++] = same;
    here[t] = e;
  }
}

/** The examples of one chain in the form mStepU reads (typed arrays; structured-cloneable). */
export interface CouplingExamples {
  n: number;
  base: Float64Array;
  parents: Int32Array;
  row: Int32Array;
  deg: Int32Array;
  chosen: Int32Array;
  /**
   * same[e] = d >= 0: example e is example d (an earlier kept sample of the same sequence drew the same
   * source, parents and move at that frame), so its terms are d's (mStepU's kernel reuses them); -1: new.
   */
  same: Int32Array;
}

function examplesOf(ex: ChainExamples): CouplingExamples {
  return {
    n: ex.row.n,
    base: ex.base.view(),
    parents: ex.parents.view(),
    row: ex.row.view(),
    deg: ex.deg.view(),
    chosen: ex.chosen.view(),
    same: ex.same.view(),
  };
}

/** What mStepU needs of the model for chain c: sizes, targets, the current tables U[c][d]. */
export interface CouplingMStepInput {
  c: number;
  /** States per chain. */
  sizes: number[];
  /** Chain c's edge targets and largest out-degree. */
  tgt: Int32Array;
  maxDeg: number;
  /** U[c][d] (null for d = c). */
  U: (Float64Array | null)[];
  ex: CouplingExamples;
  lambda: number;
}

export function mStepInput(
  m: CoupledStructure,
  c: number,
  ex: CouplingExamples,
  lambda: number,
): CouplingMStepInput {
  return {
    c,
    sizes: m.chains.map((ch) => ch.N),
    tgt: m.chains[c].tgt,
    maxDeg: m.chains[c].maxDeg,
    U: m.U[c],
    ex,
    lambda,
  };
}

/**
 * M-step of chain c's coupling tables: min -sum log p(chosen) + lambda/2 ||U||^2 (per kept sample), by
 * L-BFGS from the current tables. Returns the new tables (d = c: null) and the objective. A pure function
 * of its input, so it runs in any thread.
 */
export function mStepU(input: CouplingMStepInput): { U: (Float64Array | null)[]; objective: number } {
  const { c, sizes, tgt, maxDeg, ex, lambda } = input;
  const C = sizes.length;
  const Nc = sizes[c];
  const parents: number[] = [];
  const offsets: number[] = [];
  let size = 0;
  for (let d = 0; d < C; d++)
    if (d !== c) {
      parents.push(d);
      offsets.push(size);
      size += sizes[d] * Nc;
    }
  const x0 = new Float64Array(size);
  for (const [q, d] of parents.entries()) x0.set(input.U[d]!, offsets[q]);
  const { n, base, deg, chosen } = ex;
  const nPar = parents.length;
  // ix[(e*maxDeg + k)*nPar + q]: where in x the logit of successor k of example e reads parent q's entry.
  const fillIx = (ix: Int32Array) => {
    for (let e = 0; e < n; e++)
      for (let k = 0; k < deg[e]; k++) {
        const j = tgt[ex.row[e] + k];
        for (let q = 0; q < nPar; q++)
          ix[(e * maxDeg + k) * nPar + q] = offsets[q] + ex.parents[e * C + parents[q]] * Nc + j;
      }
  };
  // The shipped shape's loop in WebAssembly (the same bits), else in JS below.
  const wasm =
    nPar === 5 && maxDeg === 3 ? loopFiveKernel(n, base, deg, chosen, ex.same, size, fillIx) : null;
  const ix = wasm ? new Int32Array(0) : new Int32Array(n * maxDeg * nPar);
  if (!wasm) fillIx(ix);
  const eta = new Float64Array(maxDeg);
  /**
   * The example sum of f for 6 chains on loop topologies (5 parents, 2 or 3 moves per state), unrolled:
   * the same operations in the same order as the general loop below, so the same bits (the hottest loop
   * of training).
   */
  const loopFive = (x: Float64Array, grad: Float64Array, ridge: number): number => {
    let v = ridge;
    for (let e = 0; e < n; e++) {
      const b0 = e * 3;
      let o = b0 * 5;
      const a0 = base[b0] + x[ix[o]] + x[ix[o + 1]] + x[ix[o + 2]] + x[ix[o + 3]] + x[ix[o + 4]];
      o += 5;
      const a1 = base[b0 + 1] + x[ix[o]] + x[ix[o + 1]] + x[ix[o + 2]] + x[ix[o + 3]] + x[ix[o + 4]];
      const kc = chosen[e];
      let g0: number;
      let g1: number;
      let g2 = 0;
      if (deg[e] === 3) {
        o += 5;
        const a2 = base[b0 + 2] + x[ix[o]] + x[ix[o + 1]] + x[ix[o + 2]] + x[ix[o + 3]] + x[ix[o + 4]];
        let mx = Number.NEGATIVE_INFINITY;
        if (a0 > mx) mx = a0;
        if (a1 > mx) mx = a1;
        if (a2 > mx) mx = a2;
        const e0 = Math.exp(a0 - mx);
        const e1 = Math.exp(a1 - mx);
        const e2 = Math.exp(a2 - mx);
        let z = 0;
        z += e0;
        z += e1;
        z += e2;
        v -= Math.log((kc === 0 ? e0 : kc === 1 ? e1 : e2) / z);
        g0 = e0 / z - (kc === 0 ? 1 : 0);
        g1 = e1 / z - (kc === 1 ? 1 : 0);
        g2 = e2 / z - (kc === 2 ? 1 : 0);
      } else {
        let mx = Number.NEGATIVE_INFINITY;
        if (a0 > mx) mx = a0;
        if (a1 > mx) mx = a1;
        const e0 = Math.exp(a0 - mx);
        const e1 = Math.exp(a1 - mx);
        let z = 0;
        z += e0;
        z += e1;
        v -= Math.log((kc === 0 ? e0 : e1) / z);
        g0 = e0 / z - (kc === 0 ? 1 : 0);
        g1 = e1 / z - (kc === 1 ? 1 : 0);
      }
      o = b0 * 5;
      if (g0 !== 0) for (let q = 0; q < 5; q++) grad[ix[o + q]] += g0;
      o += 5;
      if (g1 !== 0) for (let q = 0; q < 5; q++) grad[ix[o + q]] += g1;
      o += 5;
      if (g2 !== 0) for (let q = 0; q < 5; q++) grad[ix[o + q]] += g2;
    }
    return v;
  };
  const f = (x: Float64Array, grad: Float64Array): number => {
    grad.fill(0);
    let v = 0;
    for (let q = 0; q < size; q++) {
      v += 0.5 * lambda * x[q] * x[q];
      grad[q] = lambda * x[q];
    }
    if (wasm) return wasm.objective(x, grad, v);
    if (nPar === 5 && maxDeg === 3) return loopFive(x, grad, v);
    for (let e = 0; e < n; e++) {
      const dg = deg[e];
      const b0 = e * maxDeg;
      let mx = Number.NEGATIVE_INFINITY;
      for (let k = 0; k < dg; k++) {
        let a = base[b0 + k];
        const o = (b0 + k) * nPar;
        for (let q = 0; q < nPar; q++) a += x[ix[o + q]];
        eta[k] = a;
        if (a > mx) mx = a;
      }
      let z = 0;
      for (let k = 0; k < dg; k++) z += eta[k] = Math.exp(eta[k] - mx);
      const kc = chosen[e];
      v -= Math.log(eta[kc] / z);
      for (let k = 0; k < dg; k++) {
        const gk = eta[k] / z - (k === kc ? 1 : 0);
        if (gk === 0) continue;
        const o = (b0 + k) * nPar;
        for (let q = 0; q < nPar; q++) grad[ix[o + q]] += gk;
      }
    }
    return v;
  };
  let res: ReturnType<typeof minimizeLbfgs>;
  try {
    res = minimizeLbfgs(f, x0, { maxIter: 25 });
  } finally {
    wasm?.release();
  }
  const U: (Float64Array | null)[] = sizes.map(() => null);
  for (const [q, d] of parents.entries()) U[d] = res.x.slice(offsets[q], offsets[q] + sizes[d] * Nc);
  return { U, objective: res.f };
}

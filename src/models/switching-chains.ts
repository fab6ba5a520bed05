/**
 * Loop chains whose state is carried across phones: per stream, ONE loop chain (topology, interval
 * Gaussians, start distribution) shared by all 23 Animation Generators, and per generator its own
 * transitions (LHMM rows A^g, TPLHMM weights W^g). The generator active at frame t sets the transition
 * into t, so an episode is one HMM with time-varying rows (algorithms.md 1.2 with A_t = A^{g(t)}), trained
 * by Baum-Welch / GEM over whole episodes instead of over each phone alone.
 *
 * Why (a deviation from the paper, which trains and synthesizes every phone segment independently): a laugh
 * syllable is ~0.2 s (an h-like fricative then a vowel, laughter-facts.md), so a phone lasts about half a
 * shake cycle; the shake lives across phones. Cut into segments, each generator sees fragments of a cycle,
 * its chain restarts at every boundary and the pulse-locked shake is lost. With a shared state space the
 * phone sequence itself paces the loop (a vowel's rows can push the chain through the jolt, the fricative's
 * hold it), which is how the motion locks to the laugh pulses; the audio context phi_t (TPLHMM) modulates it.
 *
 * Sparse generators are shrunk to the pooled chain: their rows get a Dirichlet prior centred on the rows of
 * the chain fitted with all generators tied (`priorStrength` pseudo-transitions per state).
 *
 * Each generator also has a gain s_g on the shared emissions: under generator g a state emits
 * N(y; s_g mu_i, (s_g sigma_i)^2), i.e. y / s_g follows the shared chain. A high-intensity vowel shakes
 * two to three times as much as a low one (measured on the simulated training subjects), and a shared
 * chain without gains would give every phone the same amplitude. The M-step for u_g = 1/s_g maximises
 * n_g log u - u^2 A_g / 2 + u B_g (A_g = sum gamma y^2/sigma^2, B_g = sum gamma mu y/sigma^2), a concave
 * function whose root is u = (B + sqrt(B^2 + 4 A n)) / (2 A); sparse generators are shrunk to the pooled
 * gain by `gainPrior` pseudo-frames of the pooled statistics.
 */
import { type EmissionTemplate, DEFAULT_TEMPLATES } from './emission-templates.ts';
import {
  type ChainWorkspace,
  chainWorkspace,
  compileTopology,
  forwardBackwardScaled,
  type ScaledEmissions,
  type Topology,
} from './forward-backward.ts';
import { lhmmFromTemplate, normaliseRows, streamRange } from './loop-hmm.ts';
import type { LhmmParams, LoopChain, TplhmmParams } from './model-types.ts';
import type { RidgePrior, SoftmaxData } from './softmax-regression.ts';
import { gemStateStep, softmaxRowsInto } from './tp-loop-hmm.ts';
import {
  type GroupGaussians,
  type LhmmStats,
  type SwitchingTransitions,
  switchingPosterior,
} from './wasm-train/band-kernels.ts';
import { trainKernelsActive } from './wasm-train/train-kernels.ts';

/** One training episode of one stream, on the motion grid. */
export interface SwitchingSequence {
  /** The stream's shake (posture removed, posture.ts), T values. */
  y: ArrayLike<number>;
  /** group[t] = index of the generator active at frame t. */
  group: Int32Array;
  /** Context phi_t, T * featureDim (only read by the TPLHMM). */
  phi: ArrayLike<number>;
}

export interface SwitchingOptions {
  maxIter?: number;
  tol?: number;
  minProb?: number;
  /** Loop bounds of the LHMM M-step (loop-hmm.ts BaumWelchOptions). */
  maxBack?: number;
  minNext?: number;
  /** Dirichlet pseudo-transitions per state towards the pooled chain's rows. */
  priorStrength?: number;
  /** Learn a per-generator emission gain (false: every gain stays 1, the shared chain alone). */
  gains?: boolean;
  /** Pseudo-frames of the pooled gain statistics added to every generator's. */
  gainPrior?: number;
}

const DEFAULTS = {
  maxIter: 40,
  tol: 1e-6,
  minProb: 1e-4,
  maxBack: 0.05,
  minNext: 0.01,
  priorStrength: 20,
  gains: true,
  gainPrior: 250,
} as const satisfies Required<SwitchingOptions>;

/** A stream's shared chain and every generator's transition rows (edge order of the topology). */
export interface SwitchingLhmm {
  chain: LhmmParams;
  template: string;
  /** rows[g] = A^g per edge (nnz). */
  rows: Float64Array[];
  /** gains[g] = s_g, generator g's scale on the shared emissions (1 = the chain as it is). */
  gains: number[];
  logLik: number;
  history: number[];
}

interface Prepared {
  topo: Topology;
  gauss: GroupGaussians;
  /** The scaled emissions of every sequence, or null while the kernel computes them (posterior). */
  scaled: ScaledEmissions[] | null;
}

/** A chain's emissions scaled by a gain: N(y; s mu, (s sigma)^2). */
function scaledEmissionParams(chain: LoopChain, s: number): { means: number[]; sds: number[] } {
  return { means: chain.means.map((m) => m * s), sds: chain.sds.map((d) => d * s) };
}

const LOG_SQRT_2PI = 0.5 * Math.log(2 * Math.PI);
const EMIS_FLOOR = 1e-300;

/**
 * Scaled emissions of every sequence, frame t from the chain of its group (emissions[group[t]]): the
 * arithmetic of gaussian.ts gaussianLogEmissions then forward-backward.ts scaleEmissions, fused per frame
 * and written into `out` (same sequences, reused across EM iterations) when given.
 */
function groupEmissions(
  emissions: readonly { means: ArrayLike<number>; sds: ArrayLike<number> }[],
  seqs: readonly SwitchingSequence[],
  out?: ScaledEmissions[],
): ScaledEmissions[] {
  return scaleGroupEmissions(groupGaussians(emissions), seqs, out);
}

/** Each group's Gaussians as flat tables (N per group) for the emission loops. */
function groupGaussians(
  emissions: readonly { means: ArrayLike<number>; sds: ArrayLike<number> }[],
): GroupGaussians {
  const N = emissions[0].means.length;
  const G = emissions.length;
  const mu = new Float64Array(G * N);
  const inv = new Float64Array(G * N);
  const logSd = new Float64Array(G * N);
  for (let g = 0; g < G; g++)
    for (let j = 0; j < N; j++) {
      mu[g * N + j] = emissions[g].means[j];
      logSd[g * N + j] = Math.log(emissions[g].sds[j]) + LOG_SQRT_2PI;
      inv[g * N + j] = 1 / emissions[g].sds[j];
    }
  return { N, mu, inv, logSd };
}

function scaleGroupEmissions(
  { N, mu, inv, logSd }: GroupGaussians,
  seqs: readonly SwitchingSequence[],
  out?: ScaledEmissions[],
): ScaledEmissions[] {
  const lb = new Float64Array(N);
  return seqs.map((s, r) => {
    const T = s.y.length;
    const sc = out?.[r] ?? { emis: new Float64Array(T * N), logMax: new Float64Array(T), finite: true };
    const { emis, logMax } = sc;
    let finite = true;
    for (let t = 0; t < T; t++) {
      const o = s.group[t] * N;
      const yt = s.y[t];
      let m = Number.NEGATIVE_INFINITY;
      for (let j = 0; j < N; j++) {
        const z = (yt - mu[o + j]) * inv[o + j];
        const v = -0.5 * z * z - logSd[o + j];
        lb[j] = v;
        if (v > m) m = v;
      }
      if (!Number.isFinite(m)) {
        finite = false;
        m = 0;
      }
      logMax[t] = m;
      const row = t * N;
      for (let j = 0; j < N; j++) emis[row + j] = Math.max(Math.exp(lb[j] - m), EMIS_FLOOR);
    }
    sc.finite = finite;
    return sc;
  });
}

function prepare(
  chain: LoopChain,
  seqs: readonly SwitchingSequence[],
  gains: readonly number[],
  out?: ScaledEmissions[],
): Prepared {
  const topo = compileTopology(chain.succ);
  const gauss = groupGaussians(gains.map((g) => scaledEmissionParams(chain, g)));
  return { topo, gauss, scaled: trainKernelsActive() ? null : scaleGroupEmissions(gauss, seqs, out) };
}

/** Buffers of one E-step pass, sized for the longest sequence and reused across sequences and iterations. */
interface EStepBuffers {
  trans: Float64Array;
  xiFrames: Float64Array;
  work: ChainWorkspace;
}

function eStepBuffers(topo: Topology, seqs: readonly SwitchingSequence[]): EStepBuffers {
  let maxT = 1;
  for (const s of seqs) maxT = Math.max(maxT, s.y.length);
  return {
    trans: new Float64Array(maxT * topo.nnz),
    xiFrames: new Float64Array(maxT * topo.nnz),
    work: chainWorkspace(topo.nStates, maxT),
  };
}

/** Sufficient statistics of the gain M-step, per group: A = sum gamma y^2/sd^2, B = sum gamma mu y/sd^2, n. */
interface GainStats {
  A: Float64Array;
  B: Float64Array;
  n: Float64Array;
}

function addGainStats(stats: GainStats, chain: LoopChain, seq: SwitchingSequence, gamma: Float64Array): void {
  const N = chain.nStates;
  const inv2 = chain.sds.map((d) => 1 / (d * d));
  for (let t = 0; t < seq.y.length; t++) {
    const g = seq.group[t];
    const y = seq.y[t];
    let a = 0;
    let b = 0;
    for (let i = 0; i < N; i++) {
      const w = gamma[t * N + i] * inv2[i];
      a += w;
      b += w * chain.means[i];
    }
    stats.A[g] += a * y * y;
    stats.B[g] += b * y;
    stats.n[g] += 1;
  }
}

/** The gains s_g = 1/u_g maximising the expected log-likelihood, shrunk to the pooled gain. */
function gainStep(stats: GainStats, prior: number): number[] {
  let A = 0;
  let B = 0;
  let n = 0;
  for (let g = 0; g < stats.n.length; g++) {
    A += stats.A[g];
    B += stats.B[g];
    n += stats.n[g];
  }
  return Array.from(stats.n, (ng, g) => {
    const w = n > 0 ? prior / n : 0;
    const a = stats.A[g] + w * A;
    const b = stats.B[g] + w * B;
    const m = ng + w * n;
    if (!(a > 0) || !(m > 0)) return 1;
    return (2 * a) / (b + Math.sqrt(b * b + 4 * a * m));
  });
}

/** Per-frame rows from each frame's group (stride nnz; row t is the move t-1 -> t). */
function lhmmTrans(
  topo: Topology,
  rows: readonly Float64Array[],
  group: Int32Array,
  out: Float64Array,
): void {
  const nnz = topo.nnz;
  for (let t = 0; t < group.length; t++) out.set(rows[group[t]], t * nnz);
}

/**
 * forwardBackwardScaled of one sequence with each frame's transitions from its group, with xi per frame:
 * in the training kernel (the same bits) or in JS on the buffers. With `stats`, the kernel also adds the
 * sequence's eStepRows sums into them (`summed`).
 */
function posterior(
  p: Prepared,
  pi: ArrayLike<number>,
  seqs: readonly SwitchingSequence[],
  r: number,
  tr: SwitchingTransitions,
  buf: EStepBuffers,
  stats?: LhmmStats,
): { logLik: number; gamma: Float64Array; xi: Float64Array; summed?: boolean } {
  const { topo } = p;
  const { y, group } = seqs[r];
  const T = y.length;
  const k = p.scaled ? null : switchingPosterior(topo, pi, p.gauss, y, T, group, tr, stats);
  if (k) return { ...k, summed: stats !== undefined };
  p.scaled ??= scaleGroupEmissions(p.gauss, seqs);
  const scaled = p.scaled[r];
  const { trans, xiFrames, work } = buf;
  if ('rows' in tr) lhmmTrans(topo, tr.rows, group, trans);
  else softmaxRowsInto(topo, (t) => tr.Wf[group[t]], tr.D, tr.phi, T, trans);
  const fb = forwardBackwardScaled(topo, pi, scaled, T, trans, topo.nnz, { xiFrames, work });
  return { logLik: fb.logLik, gamma: fb.gamma, xi: xiFrames };
}

/** E-step over every sequence: LL, per-group edge counts, counts of the first state. */
function eStepRows(
  p: Prepared,
  chain: LoopChain,
  pi: ArrayLike<number>,
  rows: readonly Float64Array[],
  seqs: readonly SwitchingSequence[],
  nGroups: number,
  buf: EStepBuffers,
): { ll: number; counts: Float64Array[]; first: Float64Array; gain: GainStats } {
  const { topo } = p;
  const nnz = topo.nnz;
  const counts = Array.from({ length: nGroups }, () => new Float64Array(nnz));
  const first = new Float64Array(topo.nStates);
  const gain: GainStats = {
    A: new Float64Array(nGroups),
    B: new Float64Array(nGroups),
    n: new Float64Array(nGroups),
  };
  let ll = 0;
  const inv2 = Float64Array.from(chain.sds, (d) => 1 / (d * d));
  const stats = { inv2, means: chain.means, counts, ...gain };
  for (let r = 0; r < seqs.length; r++) {
    const T = seqs[r].y.length;
    if (T === 0) continue;
    const fb = posterior(p, pi, seqs, r, { rows }, buf, stats);
    if (!Number.isFinite(fb.logLik)) continue;
    ll += fb.logLik;
    for (let j = 0; j < topo.nStates; j++) first[j] += fb.gamma[j];
    if (fb.summed) continue;
    addGainStats(gain, chain, seqs[r], fb.gamma);
    const g = seqs[r].group;
    const xiFrames = fb.xi;
    for (let t = 1; t < T; t++) {
      const c = counts[g[t]];
      const o = t * nnz;
      for (let e = 0; e < nnz; e++) c[e] += xiFrames[o + e];
    }
  }
  return { ll, counts, first, gain };
}

function normalisedPi(first: Float64Array, minProb: number): number[] {
  let s = 0;
  for (const v of first) s += v + minProb;
  return Array.from(first, (v) => (v + minProb) / s);
}

/**
 * Baum-Welch of one stream's switching LHMM from a template, resumable: the tied phase (every group the
 * same rows) can stop after a few iterations and go on later exactly as if it had not stopped, so the
 * template choice's short runs are the first iterations of the winner's full run.
 */
class SwitchingLhmmRun {
  readonly chain: LhmmParams;
  private readonly topo: Topology;
  private readonly o: Required<SwitchingOptions>;
  private readonly buf: EStepBuffers;
  private scaled: ScaledEmissions[] | undefined;
  rows: Float64Array[];
  gains: number[];
  pi: number[];
  readonly history: number[] = [];
  /** Tied-phase iterations done, and whether that phase has converged. */
  private tiedIt = 0;
  private tiedPrev = Number.NEGATIVE_INFINITY;
  private tiedConverged = false;

  constructor(
    readonly template: EmissionTemplate,
    private readonly seqs: readonly SwitchingSequence[],
    private readonly nGroups: number,
    options: SwitchingOptions,
  ) {
    // A template's own bounds (a ladder's) replace the loop's.
    this.o = { ...DEFAULTS, ...options, ...template.bounds };
    const { lo, hi } = streamRange(seqs.map((s) => s.y));
    this.chain = lhmmFromTemplate(template, lo, hi);
    this.topo = compileTopology(this.chain.succ);
    const flat = new Float64Array(this.topo.nnz);
    for (let i = 0; i < this.topo.nStates; i++)
      for (let k = 0; k < this.chain.A[i].length; k++) flat[this.topo.rowStart[i] + k] = this.chain.A[i][k];
    this.rows = Array.from({ length: nGroups }, () => flat.slice());
    this.gains = new Array<number>(nGroups).fill(1);
    this.pi = this.chain.pi;
    this.buf = eStepBuffers(this.topo, seqs);
  }

  private step(rowsOf: (c: Float64Array[]) => Float64Array[]): { ll: number; next: () => void } {
    const p = prepare(this.chain, this.seqs, this.gains, this.scaled);
    this.scaled = p.scaled ?? undefined;
    const est = eStepRows(p, this.chain, this.pi, this.rows, this.seqs, this.nGroups, this.buf);
    this.history.push(est.ll);
    return {
      ll: est.ll,
      next: () => {
        this.rows = rowsOf(est.counts);
        this.pi = normalisedPi(est.first, this.o.minProb);
        if (this.o.gains) this.gains = gainStep(est.gain, this.o.gainPrior);
      },
    };
  }

  /** Phase 1 (tied rows) until it converges or has run `maxIter` iterations in all. */
  tied(maxIter = this.o.maxIter): void {
    const { nnz } = this.topo;
    const { minProb, maxBack, minNext, tol } = this.o;
    const tiedRows = (counts: Float64Array[]) => {
      const total = new Float64Array(nnz);
      for (const c of counts) for (let e = 0; e < nnz; e++) total[e] += c[e];
      const tied = normaliseRows(this.topo, total, minProb, maxBack, minNext);
      return counts.map(() => tied.slice());
    };
    for (; !this.tiedConverged && this.tiedIt < maxIter; this.tiedIt++) {
      const { ll, next } = this.step(tiedRows);
      if (this.tiedIt > 0 && ll - this.tiedPrev <= tol * Math.abs(ll)) {
        this.tiedConverged = true;
        break;
      }
      this.tiedPrev = ll;
      next();
    }
  }

  /**
   * Whether going on to `maxIter` tied iterations gives what a fresh run capped at `maxIter` gives: the
   * E-steps run so far must be the first ones of that run.
   */
  resumableTo(maxIter: number): boolean {
    return this.tiedConverged ? this.tiedIt < maxIter : this.tiedIt <= maxIter;
  }

  tiedResult(): SwitchingLhmm {
    return {
      chain: { ...this.chain, pi: this.pi },
      template: this.template.name,
      rows: this.rows,
      gains: this.gains,
      logLik: this.history[this.history.length - 1],
      history: this.history,
    };
  }

  /**
   * Phase 2: per group, its own counts plus the tied rows as a Dirichlet prior. LL + log prior never
   * decreases within this phase (MAP EM). Ends the run.
   */
  own(): SwitchingLhmm {
    const { nnz } = this.topo;
    const { minProb, maxBack, minNext, tol, priorStrength, maxIter } = this.o;
    const center = this.rows[0].slice();
    const ownRows = (counts: Float64Array[]) =>
      counts.map((c) => {
        const withPrior = new Float64Array(nnz);
        for (let e = 0; e < nnz; e++) withPrior[e] = c[e] + priorStrength * center[e];
        return normaliseRows(this.topo, withPrior, minProb, maxBack, minNext);
      });
    let prev = Number.NEGATIVE_INFINITY;
    let ll = this.history[this.history.length - 1];
    for (let it = 0; it < maxIter; it++) {
      const est = this.step(ownRows);
      ll = est.ll;
      if (it > 0 && ll - prev <= tol * Math.abs(ll)) break;
      prev = ll;
      est.next();
    }
    this.chain.pi = this.pi;
    return {
      chain: this.chain,
      template: this.template.name,
      rows: this.rows,
      gains: this.gains,
      logLik: ll,
      history: this.history,
    };
  }
}

/**
 * Baum-Welch of one stream's switching LHMM from a template: first all groups tied (one row set), then
 * each group's rows from its own counts plus the tied rows as a Dirichlet prior. LL + log prior never
 * decreases within the second phase (MAP EM).
 */
export function trainSwitchingLhmm(
  template: EmissionTemplate,
  seqs: readonly SwitchingSequence[],
  nGroups: number,
  options: SwitchingOptions = {},
  tiedOnly = false,
): SwitchingLhmm {
  const run = new SwitchingLhmmRun(template, seqs, nGroups, options);
  run.tied();
  return tiedOnly ? run.tiedResult() : run.own();
}

/** Tied Baum-Welch iterations the template choice runs per template. */
const CHOICE_ITERATIONS = 12;

/**
 * The template whose tied chain (every generator the same rows) has the best training LL after a short
 * Baum-Welch, then trained fully (templates differ little in size: 4-12 states). The winner's short run
 * goes on into its full run (the same iterations a fresh run would repeat).
 */
export function chooseSwitchingLhmm(
  seqs: readonly SwitchingSequence[],
  nGroups: number,
  options: SwitchingOptions = {},
  templates: readonly EmissionTemplate[] = DEFAULT_TEMPLATES,
): SwitchingLhmm {
  let best: { run: SwitchingLhmmRun; ll: number } | null = null;
  for (const t of templates) {
    const run = new SwitchingLhmmRun(t, seqs, nGroups, options);
    run.tied(CHOICE_ITERATIONS);
    const ll = run.tiedResult().logLik;
    if (!best || ll > best.ll) best = { run, ll };
  }
  const { run } = best!;
  if (!run.resumableTo(options.maxIter ?? DEFAULTS.maxIter))
    return trainSwitchingLhmm(run.template, seqs, nGroups, options);
  run.tied();
  return run.own();
}

/** Rows of group g as A[i][k] (model-types.ts layout). */
export function rowsOf(topo: Topology, edges: Float64Array): number[][] {
  return Array.from({ length: topo.nStates }, (_, i) =>
    Array.from(edges.subarray(topo.rowStart[i], topo.rowStart[i + 1])),
  );
}

export interface SwitchingTplhmmOptions {
  maxIter?: number;
  tol?: number;
  newtonIter?: number;
  /** Ridge on the intercepts towards the LHMM's, times the occupancy (tp-loop-hmm.ts GemOptions). */
  lambdaBias?: number;
  lambdaSlope?: number;
  pruneWeight?: number;
}

export interface SwitchingTplhmm {
  /** W[g] = the TPLHMM weights of group g, [i][k][d]. */
  W: number[][][][];
  logLik: number;
  history: number[];
}

/** Per-frame softmax rows from each frame's group weights (flat Wf[g][e*D + d]). */
function tplhmmTransInto(
  topo: Topology,
  Wf: readonly Float64Array[],
  D: number,
  seq: SwitchingSequence,
  out: Float64Array,
): void {
  softmaxRowsInto(topo, (t) => Wf[seq.group[t]], D, seq.phi, seq.group.length, out);
}

/**
 * The regression examples of one (group, source state): weight gamma_{t-1}(i), soft targets
 * xi_t(e) / gamma_{t-1}(i) over the state's K edges, features phi_t; typed arrays that grow by doubling.
 */
class ExampleBuffer {
  size = 0;
  private w = new Float64Array(64);
  private q: Float64Array;
  private x: Float64Array;

  constructor(
    private readonly K: number,
    private readonly D: number,
  ) {
    this.q = new Float64Array(64 * K);
    this.x = new Float64Array(64 * D);
  }

  clear(): void {
    this.size = 0;
  }

  add(w: number, xi: ArrayLike<number>, xiAt: number, phi: ArrayLike<number>, phiAt: number): void {
    const { K, D } = this;
    if (this.size === this.w.length) {
      const grow = (a: Float64Array) => {
        const b = new Float64Array(a.length * 2);
        b.set(a);
        return b;
      };
      this.w = grow(this.w);
      this.q = grow(this.q);
      this.x = grow(this.x);
    }
    const m = this.size++;
    this.w[m] = w;
    for (let k = 0; k < K; k++) this.q[m * K + k] = xi[xiAt + k] / w;
    for (let d = 0; d < D; d++) this.x[m * D + d] = phi[phiAt + d];
  }

  weights(): Float64Array {
    return this.w.subarray(0, this.size);
  }

  data(): SoftmaxData {
    const { K, D, size } = this;
    return {
      nClasses: K,
      dim: D,
      nExamples: size,
      features: this.x.subarray(0, size * D),
      targets: this.q.subarray(0, size * K),
      weights: this.w.subarray(0, size),
    };
  }
}

/**
 * GEM of one stream's switching TPLHMM (paper eq. 1; algorithms.md 2.2-2.5), started at the switching
 * LHMM (W^g_ij = [log A^g_ij, 0...]): the E-step runs whole episodes with each frame's group weights, the
 * M-step fits each (group, source state) regression on the frames where that group is active. The ridge
 * centre is the start, so the penalised objective never decreases.
 */
export function trainSwitchingTplhmm(
  lhmm: SwitchingLhmm,
  seqs: readonly SwitchingSequence[],
  featureDim: number,
  options: SwitchingTplhmmOptions = {},
): SwitchingTplhmm {
  const maxIter = options.maxIter ?? 20;
  const tol = options.tol ?? 1e-6;
  const newtonIter = options.newtonIter ?? 3;
  const lambdaBias = options.lambdaBias ?? 1;
  const lambdaSlope = options.lambdaSlope ?? 10;
  const pruneWeight = options.pruneWeight ?? 1e-3;
  const minWeight = 1e-12;
  const D = featureDim;
  const p = prepare(lhmm.chain, seqs, lhmm.gains);
  const { topo } = p;
  const { nnz, rowStart, nStates: N } = topo;
  const G = lhmm.rows.length;
  const Wf = lhmm.rows.map((r) => {
    const w = new Float64Array(nnz * D);
    for (let e = 0; e < nnz; e++) w[e * D] = Math.log(r[e]);
    return w;
  });
  const center = Wf.map((w) => w.slice());
  let priors: RidgePrior[][] | null = null;
  const history: number[] = [];
  let prevObj = Number.NEGATIVE_INFINITY;
  let ll = 0;
  const buf = eStepBuffers(topo, seqs);
  // The M-step examples of each (group, source state), refilled at every E-step.
  const ex = Array.from({ length: G }, () =>
    Array.from({ length: N }, (_, i) => new ExampleBuffer(rowStart[i + 1] - rowStart[i], D)),
  );
  for (let it = 0; ; it++) {
    // The last E-step only measures the LL; its examples would never be used.
    const collect = !priors || it < maxIter;
    for (const row of ex) for (const b of row) b.clear();
    ll = 0;
    for (let r = 0; r < seqs.length; r++) {
      const s = seqs[r];
      const T = s.y.length;
      if (T === 0) continue;
      const fb = posterior(p, lhmm.chain.pi, seqs, r, { Wf, D, phi: s.phi }, buf);
      if (!Number.isFinite(fb.logLik)) continue;
      ll += fb.logLik;
      if (!collect) continue;
      const gamma = fb.gamma;
      const xiFrames = fb.xi;
      for (let t = 1; t < T; t++) {
        const exg = ex[s.group[t]];
        for (let i = 0; i < N; i++) {
          const w = gamma[(t - 1) * N + i];
          if (w < minWeight) continue;
          exg[i].add(w, xiFrames, t * nnz + rowStart[i], s.phi, t * D);
        }
      }
    }
    if (!priors)
      priors = Wf.map((_, g) =>
        Array.from({ length: N }, (_, i) => {
          const K = rowStart[i + 1] - rowStart[i];
          let occ = 0;
          const wts = ex[g][i].weights();
          for (let m = 0; m < wts.length; m++) occ += wts[m];
          const c = new Float64Array(K * D);
          const lambda = new Float64Array(K * D);
          for (let k = 0; k < K; k++)
            for (let d = 0; d < D; d++) {
              c[k * D + d] = center[g][(rowStart[i] + k) * D + d];
              lambda[k * D + d] = d === 0 ? lambdaBias * Math.max(occ, 1) : lambdaSlope;
            }
          return { center: c, lambda };
        }),
      );
    let pen = 0;
    for (let g = 0; g < G; g++)
      for (let i = 0; i < N; i++) {
        const pr = priors[g][i];
        for (let q = 0; q < pr.center.length; q++) {
          const diff = Wf[g][rowStart[i] * D + q] - pr.center[q];
          pen += 0.5 * pr.lambda[q] * diff * diff;
        }
      }
    const obj = ll - pen;
    history.push(ll);
    if ((it > 0 && obj - prevObj <= tol * Math.abs(obj)) || it >= maxIter) break;
    prevObj = obj;
    for (let g = 0; g < G; g++)
      for (let i = 0; i < N; i++) {
        const K = rowStart[i + 1] - rowStart[i];
        if (K < 2 || ex[g][i].size === 0) continue;
        const W0 = Wf[g].slice(rowStart[i] * D, rowStart[i + 1] * D);
        const W = gemStateStep(ex[g][i].data(), priors[g][i], W0, newtonIter, pruneWeight);
        if (W) Wf[g].set(W, rowStart[i] * D);
      }
  }
  const W = Wf.map((w) =>
    Array.from({ length: N }, (_, i) =>
      Array.from({ length: rowStart[i + 1] - rowStart[i] }, (_, k) =>
        Array.from(w.subarray((rowStart[i] + k) * D, (rowStart[i] + k + 1) * D)),
      ),
    ),
  );
  return { W, logLik: ll, history };
}

/** Group g's TPLHMM as a plain chain (the shared emissions scaled by its gain, its own W). */
export function tplhmmOfGroup(lhmm: SwitchingLhmm, tp: SwitchingTplhmm, g: number): TplhmmParams {
  return { ...groupChain(lhmm, g), featureDim: tp.W[g][0][0].length, W: tp.W[g] };
}

/** A copy of the shared topology and start distribution, with the emissions scaled by group g's gain. */
function groupChain(lhmm: SwitchingLhmm, g: number): LoopChain {
  const ch = lhmm.chain;
  return {
    nStates: ch.nStates,
    succ: ch.succ.map((r) => r.slice()),
    ...scaledEmissionParams(ch, lhmm.gains[g]),
    pi: ch.pi.slice(),
  };
}

/** Group g's LHMM as a plain chain. */
export function lhmmOfGroup(lhmm: SwitchingLhmm, g: number): LhmmParams {
  return { ...groupChain(lhmm, g), A: rowsOf(compileTopology(lhmm.chain.succ), lhmm.rows[g]) };
}

/**
 * Exact log-likelihood of sequences under per-group chains that share one topology: each frame's group
 * gives its emissions and either its LHMM rows (tplhmm null) or its TPLHMM weights.
 */
export function switchingLogLik(
  lhmm: readonly LhmmParams[],
  tplhmm: readonly TplhmmParams[] | null,
  seqs: readonly SwitchingSequence[],
): number {
  const topo = compileTopology(lhmm[0].succ);
  const scaled = groupEmissions(lhmm, seqs);
  const nnz = topo.nnz;
  const rows = lhmm.map((l) => Float64Array.from(l.A.flat()));
  const D = tplhmm ? tplhmm[0].featureDim : 0;
  const Wf = tplhmm ? tplhmm.map((tp) => Float64Array.from(tp.W.flat(2))) : null;
  let ll = 0;
  for (let r = 0; r < seqs.length; r++) {
    const T = seqs[r].y.length;
    if (T === 0) continue;
    const trans = new Float64Array(T * nnz);
    if (Wf) tplhmmTransInto(topo, Wf, D, seqs[r], trans);
    else lhmmTrans(topo, rows, seqs[r].group, trans);
    ll += forwardBackwardScaled(topo, lhmm[0].pi, scaled[r], T, trans, nnz).logLik;
  }
  return ll;
}

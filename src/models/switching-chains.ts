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
  compileTopology,
  forwardBackwardScaled,
  type ScaledEmissions,
  scaleEmissions,
  type Topology,
} from './forward-backward.ts';
import { gaussianLogEmissions } from './gaussian.ts';
import { lhmmFromTemplate, normaliseRows, streamRange } from './loop-hmm.ts';
import type { LhmmParams, LoopChain, TplhmmParams } from './model-types.ts';
import type { RidgePrior, SoftmaxData } from './softmax-regression.ts';
import { gemStateStep, softmaxRowsInto } from './tp-loop-hmm.ts';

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
  scaled: ScaledEmissions[];
}

/** A chain's emissions scaled by a gain: N(y; s mu, (s sigma)^2). */
function scaledEmissionParams(chain: LoopChain, s: number): { means: number[]; sds: number[] } {
  return { means: chain.means.map((m) => m * s), sds: chain.sds.map((d) => d * s) };
}

/** Scaled emissions of every sequence, frame t from the chain of its group (emissions[group[t]]). */
function groupEmissions(
  emissions: readonly { means: ArrayLike<number>; sds: ArrayLike<number> }[],
  seqs: readonly SwitchingSequence[],
): ScaledEmissions[] {
  const N = emissions[0].means.length;
  return seqs.map((s) => {
    const T = s.y.length;
    const logB = new Float64Array(T * N);
    for (let a = 0; a < T; ) {
      let b = a + 1;
      while (b < T && s.group[b] === s.group[a]) b++;
      const e = emissions[s.group[a]];
      logB.set(gaussianLogEmissions(Array.prototype.slice.call(s.y, a, b), e.means, e.sds), a * N);
      a = b;
    }
    return scaleEmissions(logB, T, N);
  });
}

function prepare(chain: LoopChain, seqs: readonly SwitchingSequence[], gains: readonly number[]): Prepared {
  const topo = compileTopology(chain.succ);
  return {
    topo,
    scaled: groupEmissions(
      gains.map((g) => scaledEmissionParams(chain, g)),
      seqs,
    ),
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

/** E-step over every sequence: LL, per-group edge counts, counts of the first state. */
function eStepRows(
  p: Prepared,
  chain: LoopChain,
  pi: ArrayLike<number>,
  rows: readonly Float64Array[],
  seqs: readonly SwitchingSequence[],
  nGroups: number,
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
  for (let r = 0; r < seqs.length; r++) {
    const T = seqs[r].y.length;
    if (T === 0) continue;
    const trans = new Float64Array(T * nnz);
    lhmmTrans(topo, rows, seqs[r].group, trans);
    const xiFrames = new Float64Array(T * nnz);
    const fb = forwardBackwardScaled(topo, pi, p.scaled[r], T, trans, nnz, { xiFrames });
    if (!Number.isFinite(fb.logLik)) continue;
    ll += fb.logLik;
    for (let j = 0; j < topo.nStates; j++) first[j] += fb.gamma[j];
    addGainStats(gain, chain, seqs[r], fb.gamma);
    const g = seqs[r].group;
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
  const o = { ...DEFAULTS, ...options };
  const { lo, hi } = streamRange(seqs.map((s) => s.y));
  const chain = lhmmFromTemplate(template, lo, hi);
  const topo = compileTopology(chain.succ);
  const nnz = topo.nnz;
  const flat = new Float64Array(nnz);
  for (let i = 0; i < topo.nStates; i++)
    for (let k = 0; k < chain.A[i].length; k++) flat[topo.rowStart[i] + k] = chain.A[i][k];
  let rows: Float64Array[] = Array.from({ length: nGroups }, () => flat.slice());
  let gains = new Array<number>(nGroups).fill(1);
  let pi = chain.pi;
  const history: number[] = [];
  const step = (rowsOf: (c: Float64Array[]) => Float64Array[]) => {
    const est = eStepRows(prepare(chain, seqs, gains), chain, pi, rows, seqs, nGroups);
    history.push(est.ll);
    return {
      ll: est.ll,
      next: () => {
        rows = rowsOf(est.counts);
        pi = normalisedPi(est.first, o.minProb);
        if (o.gains) gains = gainStep(est.gain, o.gainPrior);
      },
    };
  };
  // Phase 1: tied rows.
  const tiedRows = (counts: Float64Array[]) => {
    const total = new Float64Array(nnz);
    for (const c of counts) for (let e = 0; e < nnz; e++) total[e] += c[e];
    const tied = normaliseRows(topo, total, o.minProb, o.maxBack, o.minNext);
    return counts.map(() => tied.slice());
  };
  let prev = Number.NEGATIVE_INFINITY;
  for (let it = 0; it < o.maxIter; it++) {
    const { ll, next } = step(tiedRows);
    if (it > 0 && ll - prev <= o.tol * Math.abs(ll)) break;
    prev = ll;
    next();
  }
  if (tiedOnly)
    return {
      chain: { ...chain, pi },
      template: template.name,
      rows,
      gains,
      logLik: history[history.length - 1],
      history,
    };
  // Phase 2: per group, shrunk to the tied rows.
  const center = rows[0].slice();
  const ownRows = (counts: Float64Array[]) =>
    counts.map((c) => {
      const withPrior = new Float64Array(nnz);
      for (let e = 0; e < nnz; e++) withPrior[e] = c[e] + o.priorStrength * center[e];
      return normaliseRows(topo, withPrior, o.minProb, o.maxBack, o.minNext);
    });
  prev = Number.NEGATIVE_INFINITY;
  let ll = history[history.length - 1];
  for (let it = 0; it < o.maxIter; it++) {
    const est = step(ownRows);
    ll = est.ll;
    if (it > 0 && ll - prev <= o.tol * Math.abs(ll)) break;
    prev = ll;
    est.next();
  }
  chain.pi = pi;
  return { chain, template: template.name, rows, gains, logLik: ll, history };
}

/**
 * The template whose tied chain (every generator the same rows) has the best training LL after a short
 * Baum-Welch, then trained fully (templates differ little in size: 4-12 states).
 */
export function chooseSwitchingLhmm(
  seqs: readonly SwitchingSequence[],
  nGroups: number,
  options: SwitchingOptions = {},
  templates: readonly EmissionTemplate[] = DEFAULT_TEMPLATES,
): SwitchingLhmm {
  let best: { t: EmissionTemplate; ll: number } | null = null;
  for (const t of templates) {
    const ll = trainSwitchingLhmm(t, seqs, nGroups, { ...options, maxIter: 12 }, true).logLik;
    if (!best || ll > best.ll) best = { t, ll };
  }
  return trainSwitchingLhmm(best!.t, seqs, nGroups, options);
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
  for (let it = 0; ; it++) {
    const feats: number[][][] = Array.from({ length: G }, () => Array.from({ length: N }, () => []));
    const targs: number[][][] = Array.from({ length: G }, () => Array.from({ length: N }, () => []));
    const wts: number[][][] = Array.from({ length: G }, () => Array.from({ length: N }, () => []));
    ll = 0;
    for (let r = 0; r < seqs.length; r++) {
      const s = seqs[r];
      const T = s.y.length;
      if (T === 0) continue;
      const trans = new Float64Array(T * nnz);
      tplhmmTransInto(topo, Wf, D, s, trans);
      const xiFrames = new Float64Array(T * nnz);
      const fb = forwardBackwardScaled(topo, lhmm.chain.pi, p.scaled[r], T, trans, nnz, { xiFrames });
      if (!Number.isFinite(fb.logLik)) continue;
      ll += fb.logLik;
      for (let t = 1; t < T; t++) {
        const g = s.group[t];
        for (let i = 0; i < N; i++) {
          const w = fb.gamma[(t - 1) * N + i];
          if (w < minWeight) continue;
          wts[g][i].push(w);
          for (let e = rowStart[i]; e < rowStart[i + 1]; e++) targs[g][i].push(xiFrames[t * nnz + e] / w);
          for (let d = 0; d < D; d++) feats[g][i].push(s.phi[t * D + d]);
        }
      }
    }
    if (!priors)
      priors = Wf.map((_, g) =>
        Array.from({ length: N }, (_, i) => {
          const K = rowStart[i + 1] - rowStart[i];
          let occ = 0;
          for (const w of wts[g][i]) occ += w;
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
        if (K < 2 || wts[g][i].length === 0) continue;
        const data: SoftmaxData = {
          nClasses: K,
          dim: D,
          nExamples: wts[g][i].length,
          features: Float64Array.from(feats[g][i]),
          targets: Float64Array.from(targs[g][i]),
          weights: Float64Array.from(wts[g][i]),
        };
        const W0 = Wf[g].slice(rowStart[i] * D, rowStart[i + 1] * D);
        const W = gemStateStep(data, priors[g][i], W0, newtonIter, pruneWeight);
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
  const p: Prepared = { topo, scaled: groupEmissions(lhmm, seqs) };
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
    ll += forwardBackwardScaled(topo, lhmm[0].pi, p.scaled[r], T, trans, nnz).logLik;
  }
  return ll;
}

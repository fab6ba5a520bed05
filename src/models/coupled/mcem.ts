/**
 * Monte Carlo EM for the CTPLHMM (algorithms.md 3.3 "Training"):
 *  1. the chains start as independent TPLHMMs (U = 0 or the given U);
 *  2. each sequence's joint path starts as one FFBS draw per chain from its own TPLHMM posterior;
 *  3. iteration k: B_k blocked-Gibbs sweeps (B_1 = burnIn, later `sweeps`, warm-started from the last
 *     path), then K_k kept sweeps (K growing linearly from samplesMin to samples) whose moves fill the
 *     M-step examples with weight 1/K; the M-step (mstep.ts) maximises each chain's penalised expected
 *     transition log-likelihood over (W^c, U^{c,d}) by L-BFGS;
 *  4. stop after `iterations` or when the M-step's relative gain falls below `tol` (a plateau: the
 *     parameters are a fixed point of the Monte Carlo E-step up to its noise).
 */
import type { Rng } from '../../core/prng.ts';
import { type FfbsWorkspace, gibbsSweep, initialPaths, makeWorkspace, pathLogJoint } from './gibbs-ffbs.ts';
import { ExampleBuilder, mStep } from './mstep.ts';
import { type CoupledStructure, type SequenceFrames, refreshOwnFactors } from './structure.ts';

export interface McemOptions {
  iterations: number;
  burnIn: number;
  sweeps: number;
  samplesMin: number;
  samples: number;
  lambdaW: number | readonly Float64Array[];
  lambdaU: number;
  fixU: boolean;
  tol: number;
  minIterations: number;
  /** L-BFGS iterations per chain and M-step (warm-started; GEM needs only an increase). */
  mStepIterations: number;
  rng: Rng;
  onIteration?: (info: McemIterationInfo, current: () => CoupledStructure) => 'stop' | undefined;
}

export interface McemIterationInfo {
  iteration: number;
  burnSweeps: number;
  samples: number;
  /** Mean over kept samples of log P(S, y) (complete data), summed over sequences, under the E-step parameters. */
  completeLogLik: number;
  /** Penalised M-step objective (negative expected transition log-likelihood + ridge), before and after. */
  mStepBefore: number;
  mStepAfter: number;
  /** (before - after) / |before|. */
  relativeGain: number;
  /** Root mean square of all coupling entries after the M-step. */
  uRms: number;
  /** Distinct (sequence, frame, previous joint state) examples in the M-step. */
  examples: number;
  seconds: number;
}

export function uRms(m: CoupledStructure): number {
  let s = 0;
  let n = 0;
  for (let c = 0; c < m.C; c++)
    for (let d = 0; d < m.C; d++) {
      const u = m.U[c][d];
      if (!u) continue;
      for (let q = 0; q < u.length; q++) s += u[q] * u[q];
      n += u.length;
    }
  return n > 0 ? Math.sqrt(s / n) : 0;
}

export function runMcem(m: CoupledStructure, seqs: SequenceFrames[], opts: McemOptions): McemIterationInfo[] {
  const log: McemIterationInfo[] = [];
  const rng = opts.rng;
  const W0 = m.chains.map((ch) => Float64Array.from(ch.W));
  const maxT = Math.max(1, ...seqs.map((s) => s.T));
  const ws: FfbsWorkspace = makeWorkspace(m, maxT);
  const order = new Int32Array(m.C);
  const paths = seqs.map((seq, r) => initialPaths(m, seq, rng.fork(`init-${r}`), ws));
  const seqRng = seqs.map((_, r) => rng.fork(`gibbs-${r}`));
  for (let it = 1; it <= opts.iterations; it++) {
    const t0 = performance.now();
    const burn = it === 1 ? opts.burnIn : opts.sweeps;
    const K =
      opts.iterations <= 1
        ? opts.samples
        : Math.round(opts.samplesMin + ((opts.samples - opts.samplesMin) * (it - 1)) / (opts.iterations - 1));
    const builder = new ExampleBuilder(m);
    let complete = 0;
    for (let r = 0; r < seqs.length; r++) {
      const seq = seqs[r];
      const states = paths[r];
      const g = seqRng[r];
      if (seq.T < 1) continue;
      for (let b = 0; b < burn; b++) gibbsSweep(m, seq, states, g, ws, order);
      for (let k = 0; k < K; k++) {
        gibbsSweep(m, seq, states, g, ws, order);
        builder.addPath(m, r, states, seq.phi, 1 / K);
        complete += pathLogJoint(m, seq, states) / K;
      }
    }
    const ex = builder.build();
    const res = mStep(m, ex, {
      lambdaW: opts.lambdaW,
      lambdaU: opts.lambdaU,
      W0,
      fixU: opts.fixU,
      maxIter: opts.mStepIterations,
    });
    for (const seq of seqs) refreshOwnFactors(m, seq);
    const gain = (res.before - res.after) / Math.max(1e-300, Math.abs(res.before));
    const info: McemIterationInfo = {
      iteration: it,
      burnSweeps: burn,
      samples: K,
      completeLogLik: complete,
      mStepBefore: res.before,
      mStepAfter: res.after,
      relativeGain: gain,
      uRms: uRms(m),
      examples: ex.n,
      seconds: (performance.now() - t0) / 1000,
    };
    log.push(info);
    const verdict = opts.onIteration?.(info, () => m);
    if (verdict === 'stop') break;
    if (it >= opts.minIterations && gain < opts.tol) break;
  }
  return log;
}

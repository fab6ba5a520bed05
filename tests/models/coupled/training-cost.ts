/**
 * Training cost of the CTPLHMM at a realistic size (algorithms.md 3.4): 6 streams, N = 10 loop states,
 * 6 features (as context-features.ts), 2000 frames per generator as 20 segments of 100 frames, 10 MCEM iterations with up to 20
 * kept sweeps. A Bench for tests/bench (see bench-api.ts): the coordinator can wire it with
 * `export { default } from '../models/coupled/training-cost.ts'` in tests/bench/coupled.bench.ts.
 */
import { Rng } from '../../../src/core/prng.ts';
import {
  compileCoupledModel,
  coupledLogLikelihood,
  initCoupled,
  sampleCoupledStates,
  trainCoupled,
} from '../../../src/models/coupled-tplhmm.ts';
import type { Bench, BenchFigure } from '../../bench/bench-api.ts';
import { toyCoupled, toySequence } from './toy-models.ts';

function cpuSeconds(): number {
  const u = process.cpuUsage();
  return (u.user + u.system) / 1e6;
}

export interface TrainingCost {
  frames: number;
  cpuSeconds: number;
  wallSeconds: number;
  iterations: number;
  perIteration: { seconds: number; examples: number; samples: number }[];
  synthMsPer60s: number;
  pfSecondsPerSegment: number;
}

export function measureTrainingCost(quick = false, segmentFrames = 100): TrainingCost {
  const truth = toyCoupled(6, 10, 6, 71, 0.5, 0.5);
  const rng = new Rng(72);
  const nSeg = Math.round((quick ? 500 : 2000) / segmentFrames);
  const seqs = Array.from({ length: nSeg }, () => toySequence(truth, segmentFrames, rng));
  const init = initCoupled(truth.chains);
  const c0 = cpuSeconds();
  const w0 = performance.now();
  // The settings src/models/train-generators.ts uses (20 kept sweeps at the end).
  const res = trainCoupled(init, seqs, { rng: new Rng(73), iterations: quick ? 3 : 10, samples: 20, tol: 0 });
  const cpu = cpuSeconds() - c0;
  const wall = (performance.now() - w0) / 1000;
  const T60 = 60 * 125;
  const phi = Array.from({ length: T60 }, (_, t) =>
    Float64Array.from([1, Math.sin(t / 30), Math.cos(t / 50), 0, 0, 0]),
  );
  // CPU time (the machine may be shared): synthesis of 60 s from a compiled model, as synthesize.ts does.
  const model = compileCoupledModel(res.params);
  sampleCoupledStates(model, phi, T60, new Rng(74));
  const s0 = cpuSeconds();
  const reps = 10;
  for (let r = 0; r < reps; r++) sampleCoupledStates(model, phi, T60, new Rng(75 + r));
  const synthMs = ((cpuSeconds() - s0) / reps) * 1000;
  const p0 = cpuSeconds();
  coupledLogLikelihood(model, seqs[0], { particles: 1000, rng: new Rng(76), runs: 1 });
  const pfSeconds = cpuSeconds() - p0;
  return {
    frames: nSeg * segmentFrames,
    cpuSeconds: cpu,
    wallSeconds: wall,
    iterations: res.log.length,
    perIteration: res.log.map((l) => ({ seconds: l.seconds, examples: l.examples, samples: l.samples })),
    synthMsPer60s: synthMs,
    pfSecondsPerSegment: pfSeconds,
  };
}

const bench: Bench = async ({ quick }) => {
  const r = measureTrainingCost(quick);
  const figures: BenchFigure[] = [
    {
      id: 'ctplhmm.train.cpuSecondsPerGenerator',
      label: `CTPLHMM MCEM, 6 streams x N=10, ${r.frames} frames, ${r.iterations} iterations (CPU s)`,
      value: r.cpuSeconds,
      unit: 's',
      better: 'lower',
    },
    {
      id: 'ctplhmm.synth.msPer60s',
      label: 'CTPLHMM ancestral sampling of 60 s (7500 frames, 6 streams; CPU ms)',
      value: r.synthMsPer60s,
      unit: 'ms',
      better: 'lower',
    },
    {
      id: 'ctplhmm.pf.secondsPerSegment',
      label: 'CTPLHMM particle-filter LL, 1000 particles, one training segment (CPU s)',
      value: r.pfSecondsPerSegment,
      unit: 's',
      better: 'lower',
    },
  ];
  return figures;
};

export default bench;

/**
 * Log-likelihood of segments under one generator's three models: exact forward-backward for the LHMM and
 * TPLHMM (sum over the 6 independent streams), the fully adapted particle filter of the coupled helper
 * (coupledLogLikelihood, algorithms.md 3.5) for the CTPLHMM.
 */
import { Rng } from '../core/prng.ts';
import type { GeneratorEntry, ModelLogLik } from './bundle.ts';
import { compileCoupledModel, coupledLogLikelihood } from './coupled-tplhmm.ts';
import { coupledSequences, generatorLogLik } from './train-generators.ts';
import type { TrainingSegment } from './training-data.ts';

export function evaluateGenerator(
  entry: GeneratorEntry,
  segments: readonly TrainingSegment[],
  particles: number,
  seed: number,
): ModelLogLik {
  if (segments.length === 0) return { lhmm: 0, tplhmm: 0, ctplhmm: entry.ctplhmm ? 0 : null, frames: 0 };
  const exact = generatorLogLik(entry, segments);
  let ctplhmm: number | null = null;
  if (entry.ctplhmm && particles > 0) {
    const model = compileCoupledModel(entry.ctplhmm);
    const rng = new Rng(seed);
    ctplhmm = 0;
    for (const [r, s] of coupledSequences(segments).entries())
      ctplhmm += coupledLogLikelihood(model, s, { particles, rng: rng.fork(r), runs: 1 }).mean;
  }
  return { ...exact, ctplhmm };
}

/**
 * Log-likelihood of segments under one generator's three models: exact forward-backward for the LHMM and
 * TPLHMM (sum over the 6 independent streams), and for the CTPLHMM annealed importance sampling from the
 * independent TPLHMMs (coupledLogLikelihoodAnnealed, coupled/annealed.ts). The fully adapted particle
 * filter of algorithms.md 3.5 degenerates on trained loop chains (rare back / loop moves whose need shows
 * only frames later), so it is not used for reported figures.
 */
import { Rng } from '../core/prng.ts';
import type { GeneratorEntry, ModelLogLik } from './bundle.ts';
import { coupledSegmentsLogLik, generatorLogLik } from './train-generators.ts';
import type { TrainingSegment } from './training-data.ts';

/** Annealing temperatures of the reported CTPLHMM likelihood (coupled-tplhmm.ts default). */
export const AIS_LEVELS = 50;

/** levels = 0 skips the CTPLHMM (its figure is then null). */
export function evaluateGenerator(
  entry: GeneratorEntry,
  segments: readonly TrainingSegment[],
  levels: number,
  seed: number,
): ModelLogLik {
  if (segments.length === 0) return { lhmm: 0, tplhmm: 0, ctplhmm: entry.ctplhmm ? 0 : null, frames: 0 };
  const exact = generatorLogLik(entry, segments);
  const ctplhmm =
    entry.ctplhmm && levels > 0
      ? coupledSegmentsLogLik(entry.ctplhmm, segments, levels, new Rng(seed))
      : null;
  return { ...exact, ctplhmm };
}

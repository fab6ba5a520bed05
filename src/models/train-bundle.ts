/**
 * From episodes (+ their audio features) to a validated, rounded bundle: feature normalisation from the
 * training recordings, segment cutting, fallbacks, training of every generator, provenance.
 * The CLI (src/cli/train.ts) runs the same steps with the generators spread over worker threads.
 */
import type { GeneratorKey } from '../core/phonemes.ts';
import type { AudioFeatures, Episode } from '../core/types.ts';
import {
  type Bundle,
  bundleHeader,
  type ChainState,
  type GeneratorEntry,
  roundBundle,
  validateBundle,
} from './bundle.ts';
import { fitNormalization, type FeatureNormalization } from './context-features.ts';
import { POSTURE_WINDOW } from './posture.ts';
import { cutEpisode, type TrainingSegment } from './training-data.ts';
import { trainAllGenerators, type TrainOptions } from './train-generators.ts';

export const DEFAULT_EXTRACTOR =
  'src/analysis/features.ts extractFeatures (Praat To Pitch (ac) + To Intensity, 125 fps)';

export function prepareSegments(
  episodes: readonly Episode[],
  features: readonly AudioFeatures[],
  norm?: FeatureNormalization,
  postureWindow = POSTURE_WINDOW,
): { norm: FeatureNormalization; segments: TrainingSegment[] } {
  const n = norm ?? fitNormalization(features);
  const segments = episodes.flatMap((ep, i) => cutEpisode(ep, features[i], n, 2, postureWindow));
  return { norm: n, segments };
}

export interface ProvenanceInput {
  corpus?: { name: string | null; seed: number | null; path: string | null };
  trainingSubjects: string[];
  gitCommit?: string | null;
  date?: string;
  extractor?: string;
  notes?: string[];
}

export function assembleBundle(
  norm: FeatureNormalization,
  generators: Record<GeneratorKey, GeneratorEntry>,
  options: TrainOptions,
  prov: ProvenanceInput,
  trainingSeconds: number,
  postureWindow = POSTURE_WINDOW,
  chainState: ChainState = 'restart',
): Bundle {
  const finalLogLik: Bundle['provenance']['finalLogLik'] = {};
  for (const [k, g] of Object.entries(generators)) finalLogLik[k] = g.logLik;
  const bundle: Bundle = {
    ...bundleHeader(postureWindow, chainState),
    features: { names: norm.names, normalization: norm, extractor: prov.extractor ?? DEFAULT_EXTRACTOR },
    generators,
    provenance: {
      corpus: prov.corpus ?? { name: null, seed: null, path: null },
      trainingSubjects: prov.trainingSubjects,
      seed: options.seed,
      quick: options.quick ?? false,
      gitCommit: prov.gitCommit ?? null,
      date: prov.date ?? new Date().toISOString(),
      trainingSeconds,
      finalLogLik,
      heldOut: null,
      notes: prov.notes ?? [],
    },
  };
  return validateBundle(roundBundle(bundle), 'trained bundle');
}

/** Everything in one thread (tests, small corpora). */
export function trainBundle(
  episodes: readonly Episode[],
  features: readonly AudioFeatures[],
  options: TrainOptions,
  prov: ProvenanceInput,
): Bundle {
  const t0 = performance.now();
  const { norm, segments } = prepareSegments(episodes, features);
  const notes: string[] = [];
  const generators = trainAllGenerators(segments, options, undefined, notes);
  return assembleBundle(
    norm,
    generators,
    options,
    { ...prov, notes: [...(prov.notes ?? []), ...notes] },
    (performance.now() - t0) / 1000,
  );
}

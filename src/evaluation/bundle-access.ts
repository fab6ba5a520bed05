/** ModelAccess over a trained bundle: synthesis by src/synthesis/synthesize.ts, LHMMs for state decoding. */
import type { GeneratorKey } from '../core/phonemes.ts';
import type { Bundle } from '../models/bundle.ts';
import { bundlePostureSplit, resolveGenerator } from '../models/bundle.ts';
import type { LhmmParams } from '../models/model-types.ts';
import { splitPosture } from '../models/posture.ts';
import { type SynthesisOptions, synthesize, synthesizeDetailed } from '../synthesis/synthesize.ts';
import type { ModelAccess } from './evaluation-result.ts';

/** Synthesis options the evaluation passes through unchanged (it sets model, seed and output itself). */
export type ExtraSynthesisOptions = Omit<Partial<SynthesisOptions>, 'model' | 'seed' | 'output'>;

export function bundleAccess(bundle: Bundle, extra: ExtraSynthesisOptions = {}): ModelAccess {
  return {
    synthesize: (ep, features, model, seed, output) =>
      synthesize(bundle, { phones: ep.phones, features }, { ...extra, model, seed, output }),
    // The models see the shake: the stream minus the bundle's posture low-pass (src/models/posture.ts).
    modelledSignal: (x) => splitPosture(x, bundlePostureSplit(bundle)).shake,
    synthesizeStates: (ep, features, model, seed) =>
      synthesizeDetailed(bundle, { phones: ep.phones, features }, { ...extra, model, seed, output: 'means' })
        .states,
    lhmm(key: GeneratorKey, stream: number): LhmmParams | null {
      if (!bundle.generators[key]) return null;
      return resolveGenerator(bundle, key).entry.lhmm?.chains[stream] ?? null;
    },
  };
}

/** What the bundle holds, for the report: fallbacks and generators without a coupled model. */
export function bundleSummary(bundle: Bundle): {
  generators: number;
  fallbacks: { key: string; to: string; reason: string }[];
  withoutCtplhmm: string[];
} {
  const entries = Object.entries(bundle.generators);
  return {
    generators: entries.length,
    fallbacks: entries.flatMap(([key, g]) =>
      g.fallback ? [{ key, to: g.fallback.to, reason: g.fallback.reason }] : [],
    ),
    withoutCtplhmm: entries.filter(([, g]) => !g.fallback && !g.ctplhmm).map(([k]) => k),
  };
}

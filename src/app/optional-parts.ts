import type { AudioData, AudioFeatures, Motion, PhoneSegment } from '../core/types.ts';

/**
 * The parts of the pipeline other modules provide, found at build time with import.meta.glob so
 * the page builds (and says so honestly) while a part has not landed yet. Each loader returns
 * null when the file is absent from the build.
 */
export interface SynthesisModule {
  synthesize(
    bundle: unknown,
    input: { phones: PhoneSegment[]; features?: AudioFeatures },
    options: { model: 'lhmm' | 'tplhmm' | 'ctplhmm'; seed: number; output?: 'means' | 'smooth' },
  ): Motion;
}
export interface BundleModule {
  parseBundle(text: string, file?: string): unknown;
}
export interface FeaturesModule {
  extractFeatures(audio: AudioData): AudioFeatures;
}

const synthesisMods = import.meta.glob<SynthesisModule>('../synthesis/synthesize.ts');
const bundleMods = import.meta.glob<BundleModule>('../models/bundle.ts');
const featureMods = import.meta.glob<FeaturesModule>('../analysis/features.ts');
/** URLs of the bundled models (emitted as assets by the build). */
export const bundleUrls = import.meta.glob<string>('../../models/default.json', {
  query: '?url',
  import: 'default',
  eager: true,
});
export const phoneModelUrls = import.meta.glob<string>('../../models/phones.{onnx,json}', {
  query: '?url',
  import: 'default',
  eager: true,
});

async function first<T>(mods: Record<string, () => Promise<T>>): Promise<T | null> {
  const load = Object.values(mods)[0];
  return load ? await load() : null;
}

export const loadSynthesis = (): Promise<SynthesisModule | null> => first(synthesisMods);
export const loadBundleModule = (): Promise<BundleModule | null> => first(bundleMods);
export const loadFeatures = (): Promise<FeaturesModule | null> => first(featureMods);

export function urlOf(urls: Record<string, string>, suffix: string): string | null {
  const key = Object.keys(urls).find((k) => k.endsWith(suffix));
  return key ? urls[key] : null;
}

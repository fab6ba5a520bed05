/**
 * Node-only: the carried training of `npm run train` as one library call, from a corpus folder to a
 * scored bundle: read the corpus, features (cached per episode, missing ones extracted on the worker
 * pool), carried training with its units on the pool (train-carried.ts trainCarriedBundleWith), the
 * rounded bundle scored on the held-out subjects. src/cli/train.ts and tests/bench/training.bench.ts call it.
 */
import { readCorpus } from '../../corpus/node/corpus-reader.ts';
import type { AudioFeatures, Episode } from '../../core/types.ts';
import { type Bundle, serializeBundle, validateBundle } from '../bundle.ts';
import { swayCalibration, withSwayCalibration } from '../../synthesis/sway-calibration.ts';
import { carriedLogLik, trainCarriedBundleWith } from '../train-carried.ts';
import { poolExecutor } from './carried-executor.ts';
import { audioChecksum, FeatureCache } from './feature-cache.ts';
import type { WorkerTask } from './train-worker.ts';
import { WorkerPool } from './worker-pool.ts';

export const TRAIN_WORKER = new URL('./train-worker.ts', import.meta.url);

export const EXTRACTOR_NOTE =
  'src/analysis/features.ts extractFeatures: Praat To Pitch (ac) + To Intensity at 125 fps';

/** Each episode's features: from the cache when the audio and the extractor code are unchanged, else extracted on the pool. */
export async function featuresFor(
  episodes: readonly Episode[],
  pool: WorkerPool,
  onDone?: (ep: Episode, cached: boolean) => void,
): Promise<AudioFeatures[]> {
  const cache = new FeatureCache();
  return Promise.all(
    episodes.map(async (ep) => {
      const sum = audioChecksum(ep);
      const hit = cache.get(ep, sum);
      if (hit) {
        onDone?.(ep, true);
        return hit;
      }
      const f = await pool.run<AudioFeatures>({
        task: 'features',
        audio: ep.audio,
        name: `${ep.subject}/${ep.id}.wav`,
      } satisfies WorkerTask);
      cache.set(ep, f, sum);
      onDone?.(ep, false);
      return f;
    }),
  );
}

/** Corpus name and seed from corpus.json (the simulator's metadata), when present. */
export function corpusMeta(meta: unknown): { name: string | null; seed: number | null } {
  if (!meta || typeof meta !== 'object') return { name: null, seed: null };
  const m = meta as Record<string, unknown>;
  const gen = m.generator as Record<string, unknown> | undefined;
  const name =
    typeof m.name === 'string'
      ? m.name
      : gen && typeof gen.name === 'string'
        ? `${gen.name}${typeof gen.version === 'string' ? ` ${gen.version}` : ''}`
        : null;
  return { name, seed: typeof m.seed === 'number' ? m.seed : null };
}

export interface CarriedRunOptions {
  corpusDir: string;
  trainSubjects: string[];
  /** Held-out subjects to score (default: the corpus's other subjects; [] = none). */
  evalSubjects?: string[];
  seed: number;
  quick?: boolean;
  skipCoupled?: boolean;
  /** Read the phone sequence with the audio's response lag (train-carried.ts CarriedOptions.phoneLag). */
  phoneLag?: boolean;
  /** The shake chains' candidate templates (train-carried.ts CarriedOptions.shakeTemplates). */
  shakeTemplates?: readonly string[];
  /** The sway chains' candidate templates (train-carried.ts CarriedOptions.swayTemplates). */
  swayTemplates?: readonly string[];
  /** The posture / shake split's cutoff (train-carried.ts CarriedOptions.postureLowPassHz). */
  postureLowPassHz?: number;
  /** Scale the sway chains to the training subjects' posture-band variance (default true; synthesis/sway-calibration.ts). */
  swayCalibration?: boolean;
  /** Worker threads (1 or more; the coupling's E-step runs in this thread besides). */
  workers: number;
  gitCommit?: string | null;
  onStart?: (info: { trainEpisodes: number; evalEpisodes: number; evalSubjects: string[] }) => void;
  onFeatures?: (ep: Episode, cached: boolean, total: number) => void;
  onProgress?: (stage: string, done: number, total: number) => void;
}

export interface CarriedRun {
  bundle: Bundle;
  /** The bundle as written (serializeBundle). */
  text: string;
  evalSubjects: string[];
  /** Wall-clock seconds per phase. */
  seconds: { read: number; features: number; training: number; heldOut: number; total: number };
}

/** A subject that is not in the corpus (the caller reports it). */
export class MissingSubjectError extends Error {}

export async function trainCarriedCorpus(o: CarriedRunOptions): Promise<CarriedRun> {
  const t0 = performance.now();
  const corpus = await readCorpus(o.corpusDir);
  const present = [...new Set(corpus.episodes.map((e) => e.subject))];
  for (const s of o.trainSubjects)
    if (!present.includes(s))
      throw new MissingSubjectError(`subject "${s}" not found in ${o.corpusDir} (has ${present.join(', ')})`);
  const evalSubjects = o.evalSubjects ?? present.filter((s) => !o.trainSubjects.includes(s));
  const trainEps = corpus.episodes.filter((e) => o.trainSubjects.includes(e.subject));
  const evalEps = corpus.episodes.filter((e) => evalSubjects.includes(e.subject));
  const meta = corpusMeta(corpus.meta);
  o.onStart?.({ trainEpisodes: trainEps.length, evalEpisodes: evalEps.length, evalSubjects });
  const tRead = performance.now();
  const pool = new WorkerPool(TRAIN_WORKER, o.workers);
  try {
    const all = [...trainEps, ...evalEps];
    const feats = await featuresFor(all, pool, (ep, cached) => o.onFeatures?.(ep, cached, all.length));
    const tFeat = performance.now();
    let { bundle } = await trainCarriedBundleWith(
      trainEps,
      feats.slice(0, trainEps.length),
      {
        seed: o.seed,
        quick: o.quick,
        skipCoupled: o.skipCoupled,
        phoneLag: o.phoneLag,
        shakeTemplates: o.shakeTemplates,
        swayTemplates: o.swayTemplates,
        postureLowPassHz: o.postureLowPassHz,
        onProgress: o.onProgress,
      },
      {
        corpus: { ...meta, path: o.corpusDir },
        trainingSubjects: o.trainSubjects,
        gitCommit: o.gitCommit ?? null,
        extractor: EXTRACTOR_NOTE,
        notes: [
          'carried chains: per stream one loop chain shared by the 23 generators, trained over whole episodes with the generator switching at phone boundaries (src/models/switching-chains.ts); CTPLHMM coupling U shared by the generators (src/models/coupled/switching-coupling.ts)',
          'logLik figures are whole-episode, summed over the 6 streams; the CTPLHMM likelihood is not estimated for carried chains',
        ],
      },
      poolExecutor(pool),
    );
    if (o.swayCalibration !== false) {
      // Measured on the rounded bundle, so that calibrating a written uncalibrated bundle gives the same gains.
      const asWritten = validateBundle(JSON.parse(serializeBundle(bundle)), 'trained bundle');
      const cal = swayCalibration(asWritten, trainEps, feats.slice(0, trainEps.length), o.seed);
      if (cal) bundle = withSwayCalibration(bundle, cal);
      o.onProgress?.('sway calibration', 1, 1);
    }
    const tTrain = performance.now();
    // Held-out figures of the ROUNDED bundle (what is written).
    const rounded = validateBundle(JSON.parse(serializeBundle(bundle)), 'trained bundle');
    if (evalSubjects.length) {
      const held = carriedLogLik(rounded, evalEps, feats.slice(trainEps.length));
      bundle.provenance.heldOut = {
        subjects: evalSubjects,
        frames: held.frames,
        logLik: { lhmm: held.lhmm, tplhmm: held.tplhmm, ctplhmm: null },
      };
    }
    const tHeld = performance.now();
    bundle.provenance.notes.push(
      `total time ${((tHeld - t0) / 1000).toFixed(1)} s (features, training, evaluation)`,
    );
    const text = serializeBundle(bundle);
    validateBundle(JSON.parse(text), 'trained bundle');
    return {
      bundle,
      text,
      evalSubjects,
      seconds: {
        read: (tRead - t0) / 1000,
        features: (tFeat - tRead) / 1000,
        training: (tTrain - tFeat) / 1000,
        heldOut: (tHeld - tTrain) / 1000,
        total: (performance.now() - t0) / 1000,
      },
    };
  } finally {
    await pool.close();
  }
}

/**
 * `npm run train:phones -- --corpus data/corpus[,data/corpus-voices] [--train-subjects s1,s2] [--test-subjects s3]
 *                          [--out models/phones.onnx] [--seed 1] [--epochs 12] [--hidden 64,64]
 *                          [--stride 2] [--max-episodes N] [--augment 1] [--no-cache] [--quiet]`
 * --augment N adds N augmented copies of every training episode (augment-audio.ts: reverb, band
 * limits, noise, resampling, gain, clipping, DC; seeded). Pitch and energy are cached per episode
 * (and per augmented copy) in data/cache/features/<hash of src/analysis> unless --no-cache.
 * The held-out subjects are measured twice: clean, and each episode under one random condition
 * (seed 1001). --evaluate MODEL.onnx only measures an existing model that way (no training).
 * Several corpus folders can be given (subjects must not repeat); the held-out subjects of each
 * are scored apart (the first folder's as metrics.heldOut, the others' as metrics.heldOutVoices).
 * Trains the pseudo-phoneme transcriber on the training subjects, writes the ONNX classifier and
 * its JSON sidecar, then measures it on the held-out subjects through the shipped path
 * (onnxruntime-web + Viterbi + intensity) and stores those metrics in the sidecar.
 */
import { mkdir, readFile, writeFile } from 'node:fs/promises';
import path from 'node:path';
import { PHONES } from '../core/phonemes.ts';
import { extractFeatures } from '../analysis/features.ts';
import { Rng } from '../core/prng.ts';
import type { Episode } from '../core/types.ts';
import { audioChecksum, FeatureCache } from '../models/node/feature-cache.ts';
import { augmentAudio, DEFAULT_AUGMENT } from '../transcription/augment-audio.ts';
import { FEATURE_FPS, type FeatureOptions } from '../transcription/frame-features.ts';
import { poolScores, type TranscriptionScore } from '../transcription/evaluate-transcription.ts';
import { sidecarPathOf } from '../transcription/node/load-model-file.ts';
import { mlpForward } from '../transcription/mlp.ts';
import { mlpToOnnx } from '../transcription/onnx-export.ts';
import { loadPhoneModelFile } from '../transcription/node/load-model-file.ts';
import { loadPhoneModel, type PhoneModel, serializeSidecar } from '../transcription/phone-model.ts';
import {
  intensityAccuracyOnReference,
  intensitySamples,
  type PhoneTrainOptions,
  type PreparedEpisode,
  prepareEpisode,
  trainPhoneModel,
} from '../transcription/train-phone-model.ts';
import { listTranscribed, readTranscribed } from '../transcription/node/transcribed-folder.ts';
import { transcribeDetailed } from '../transcription/transcribe.ts';
import { intOption, parseCli, type UsageError, usageError } from './cli-args.ts';

const USAGE = `usage: npm run train:phones -- --corpus DIR[,DIR...] [--train-subjects s1,s2] [--test-subjects s3]
        [--out models/phones.onnx] [--seed 1] [--epochs 12] [--hidden 64,64] [--stride 2] [--max-episodes N]
        [--augment 1] [--mel-cmn] [--pitch-absolute] [--no-cache] [--evaluate MODEL.onnx]
        [--init MODEL.onnx] [--learning-rate 0.002]
  --init      fine-tune MODEL.onnx (its hidden sizes, normalisation and feature options) on the training subjects`;

const fail: UsageError = usageError('train:phones', USAGE);

const fmt = (x: number, d = 4) => (Number.isFinite(x) ? x.toFixed(d) : 'n/a');

function summary(label: string, s: TranscriptionScore): string {
  return (
    `${label}: frame accuracy ${fmt(s.frameAccuracy)}, phone error rate ${fmt(s.phoneErrorRate)}, ` +
    `boundary F1@20ms ${fmt(s.boundary.f1)} (P ${fmt(s.boundary.precision)}, R ${fmt(s.boundary.recall)}), ` +
    `intensity accuracy ${fmt(s.intensityAccuracy)} (${s.intensityFrames} frames), ${s.refPhones} ref / ${s.hypPhones} hyp phones`
  );
}

/** Generator, version and seed from corpus.json, so the sidecar says which corpus it was trained on. */
async function corpusIdentity(dir: string): Promise<Record<string, unknown>> {
  try {
    const meta = JSON.parse(await readFile(path.join(dir, 'corpus.json'), 'utf8')) as Record<string, unknown>;
    return {
      folder: path.basename(dir),
      simulated: meta.simulated,
      generator: meta.generator,
      seed: meta.seed,
    };
  } catch {
    return { folder: path.basename(dir) };
  }
}

/** Pitch and energy from the per-episode cache (src/models/node/feature-cache.ts) or computed and stored. */
function cachedFeatures(cache: FeatureCache | null, ep: Episode) {
  if (!cache) return extractFeatures(ep.audio, { fps: FEATURE_FPS });
  const sum = audioChecksum(ep);
  const hit = cache.get(ep, sum);
  if (hit && hit.fps === FEATURE_FPS) return hit;
  const f = extractFeatures(ep.audio, { fps: FEATURE_FPS });
  cache.set(ep, f, sum);
  return f;
}

/** Which corpus folder holds each subject (several corpora can be given, e.g. default + voice families). */
type SubjectDirs = Map<string, string>;

async function subjectDirs(dirs: string[]): Promise<SubjectDirs> {
  const out: SubjectDirs = new Map();
  for (const dir of dirs)
    for (const r of await listTranscribed(dir)) {
      const had = out.get(r.subject);
      if (had && had !== dir) fail(`subject "${r.subject}" is in both ${had} and ${dir}`);
      out.set(r.subject, dir);
    }
  return out;
}

async function readPrepared(
  dirs: SubjectDirs,
  subjects: string[],
  max: number | undefined,
  log: (m: string) => void,
  opts: { cache: FeatureCache | null; augmentCopies: number; seed: number; featureOptions: FeatureOptions },
) {
  const refs = [];
  // max applies per subject, so a quick run still sees every subject (and voice family).
  for (const subject of subjects) {
    const r = await listTranscribed(dirs.get(subject) as string, [subject]);
    refs.push(...(max === undefined ? r : r.slice(0, max)));
  }
  const chosen = refs;
  const out: PreparedEpisode[] = [];
  const audios = new Map<string, Episode['audio']>();
  const rng = new Rng(opts.seed).fork('audio-augmentation');
  let n = 0;
  for (const ref of chosen) {
    // Phone training reads no motion (a folder of recordings and TextGrids is enough).
    const ep: Episode = { ...(await readTranscribed(ref)), motion: { fps: FEATURE_FPS, streams: [] } };
    const group = `${ep.subject}/${ep.id}`;
    out.push(prepareEpisode(ep, cachedFeatures(opts.cache, ep), group, opts.featureOptions));
    audios.set(group, ep.audio);
    // Augmented copies: a seeded channel/room condition per copy (augment-audio.ts), cached under
    // their own id (the cache checks the audio checksum, so a changed recipe is recomputed).
    for (let k = 0; k < opts.augmentCopies; k++) {
      const aug = augmentAudio(ep.audio, rng.fork(`${group}/${k}`));
      const copy: Episode = { ...ep, id: `${ep.id}~aug${k}`, audio: aug.audio };
      out.push(prepareEpisode(copy, cachedFeatures(opts.cache, copy), group, opts.featureOptions));
      audios.set(`${copy.subject}/${copy.id}`, copy.audio);
    }
    if (++n % 25 === 0) log(`  read ${n}/${chosen.length} episodes of ${subjects.join(',')}`);
  }
  return { prepared: out, audios };
}

/** Seed of the augmented held-out test (not the training seed, so its conditions are new). */
const TEST_AUGMENT_SEED = 1001;

/** The shipped path (ORT + Viterbi + intensity) on the held-out subjects, clean or augmented. */
async function evaluateHeldOut(
  model: PhoneModel,
  corpus: SubjectDirs,
  testSubjects: string[],
  maxEpisodes: number | undefined,
  cache: FeatureCache | null,
  augmented: boolean,
  log: (m: string) => void,
): Promise<Record<string, unknown>> {
  const test = await readPrepared(corpus, testSubjects, maxEpisodes, log, {
    cache,
    augmentCopies: augmented ? 1 : 0,
    seed: TEST_AUGMENT_SEED,
    featureOptions: model.sidecar.featureOptions ?? {},
  });
  // Augmented: score only the augmented copy of each episode (the clean one is scored apart).
  const scored = augmented ? test.prepared.filter((e) => e.episode.id.includes('~aug')) : test.prepared;
  const items: {
    ref: PreparedEpisode['episode']['phones'];
    hyp: PreparedEpisode['episode']['phones'];
    duration: number;
  }[] = [];
  const tEval = performance.now();
  let audioSeconds = 0;
  for (const e of scored) {
    const audio = test.audios.get(`${e.episode.subject}/${e.episode.id}`);
    if (!audio) continue;
    const d = await transcribeDetailed(audio, model, { acoustic: e.base.acoustic });
    items.push({ ref: e.episode.phones, hyp: d.segments, duration: e.duration });
    audioSeconds += e.duration;
  }
  const evalSeconds = (performance.now() - tEval) / 1000;
  const score = poolScores(items);
  // Baseline: every frame the majority class of the training frames (silence), one segment.
  const counts = new Float64Array(PHONES.length);
  for (const e of scored) for (const l of e.labels) counts[l]++;
  const majority = PHONES[counts.indexOf(Math.max(...counts))];
  const baseline = poolScores(
    items.map((it) => ({ ...it, hyp: [{ label: majority, intensity: null, start: 0, end: it.duration }] })),
  );
  const oracleIntensity = intensityAccuracyOnReference(model.sidecar.intensity, intensitySamples(scored));
  // Per-class frame recall and phone counts.
  const perClass: Record<
    string,
    { refFrames: number; recall: number; refPhones: number; hypPhones: number }
  > = {};
  const { frameLabels } = await import('../transcription/evaluate-transcription.ts');
  for (const p of PHONES) perClass[p] = { refFrames: 0, recall: 0, refPhones: 0, hypPhones: 0 };
  for (const it of items) {
    const n = Math.round(it.duration * FEATURE_FPS);
    const r = frameLabels(it.ref, n, FEATURE_FPS);
    const h = frameLabels(it.hyp, n, FEATURE_FPS);
    for (let k = 0; k < n; k++) {
      perClass[r[k].label].refFrames++;
      if (r[k].label === h[k].label) perClass[r[k].label].recall++;
    }
    for (const s of it.ref) perClass[s.label].refPhones++;
    for (const s of it.hyp) perClass[s.label].hypPhones++;
  }
  for (const p of PHONES)
    perClass[p].recall = perClass[p].refFrames ? perClass[p].recall / perClass[p].refFrames : Number.NaN;
  log(
    summary(
      `held-out ${testSubjects.join(',')} (SIMULATED audio${augmented ? ', one random channel/room condition each' : ''}, ${items.length} episodes)`,
      score,
    ),
  );
  log(summary(`majority-class baseline (all ${majority})`, baseline));
  log(`intensity accuracy on reference segments (oracle segmentation): ${fmt(oracleIntensity)}`);
  log(`per-class frame recall: ${PHONES.map((p) => `${p} ${fmt(perClass[p].recall, 2)}`).join(', ')}`);
  log(
    `transcription speed: ${audioSeconds.toFixed(1)} s of audio in ${evalSeconds.toFixed(2)} s (pitch/energy reused from training-time features)`,
  );
  return {
    note: augmented
      ? `measured on SIMULATED audio (held-out ${testSubjects.join(',')}), each episode under one random channel/room condition (augment-audio.ts, seed 1001)`
      : `measured on SIMULATED audio (held-out ${testSubjects.join(',')})`,
    subjects: testSubjects,
    episodes: items.length,
    frameAccuracy: score.frameAccuracy,
    phoneErrorRate: score.phoneErrorRate,
    boundaryF1At20ms: score.boundary.f1,
    boundaryPrecision: score.boundary.precision,
    boundaryRecall: score.boundary.recall,
    intensityAccuracy: score.intensityAccuracy,
    intensityAccuracyOracleSegments: oracleIntensity,
    refPhones: score.refPhones,
    hypPhones: score.hypPhones,
    majorityBaseline: {
      label: majority,
      frameAccuracy: baseline.frameAccuracy,
      phoneErrorRate: baseline.phoneErrorRate,
    },
    perClass,
  };
}

async function main() {
  const { values } = parseCli(fail, {
    options: {
      corpus: { type: 'string' },
      'train-subjects': { type: 'string' },
      'test-subjects': { type: 'string' },
      out: { type: 'string' },
      seed: { type: 'string' },
      epochs: { type: 'string' },
      hidden: { type: 'string' },
      stride: { type: 'string' },
      'max-episodes': { type: 'string' },
      augment: { type: 'string' },
      'mel-cmn': { type: 'boolean' },
      'pitch-absolute': { type: 'boolean' },
      evaluate: { type: 'string' },
      init: { type: 'string' },
      'learning-rate': { type: 'string' },
      'no-cache': { type: 'boolean' },
      quiet: { type: 'boolean' },
      help: { type: 'boolean' },
    },
  });
  if (values.help) {
    console.log(USAGE);
    return;
  }
  const corpus = values.corpus as string | undefined;
  if (!corpus) fail('--corpus is required');
  const int = (name: string, def: number, min: number): number =>
    intOption(fail, name, values[name as keyof typeof values], min) ?? def;
  const trainSubjects = ((values['train-subjects'] as string | undefined) ?? 's1,s2')
    .split(',')
    .filter(Boolean);
  const out = (values.out as string | undefined) ?? path.join('models', 'phones.onnx');
  if (!out.toLowerCase().endsWith('.onnx')) fail(`--out must end in .onnx, got "${out}"`);
  const hidden = ((values.hidden as string | undefined) ?? '64,64').split(',').map(Number);
  if (hidden.some((h) => !Number.isInteger(h) || h < 1))
    fail(`--hidden must be positive integers, got "${values.hidden}"`);
  const seed = int('seed', 1, 0);
  const epochs = int('epochs', 12, 1);
  const stride = int('stride', 2, 1);
  const maxEpisodes = values['max-episodes'] === undefined ? undefined : int('max-episodes', 0, 1);
  const augmentCopies = int('augment', 1, 0);
  const cache = values['no-cache'] ? null : new FeatureCache();
  const featureOptions = {
    melMeanNormalisation: Boolean(values['mel-cmn']),
    pitchRelativeToRecording: !values['pitch-absolute'],
  };
  const log = values.quiet ? () => {} : (m: string) => console.log(m);

  const corpora = corpus.split(',').filter(Boolean);
  const dirs = await subjectDirs(corpora);
  const subjects = [...dirs.keys()];
  const testSubjects = values['test-subjects']
    ? (values['test-subjects'] as string).split(',').filter(Boolean)
    : subjects.filter((s) => !trainSubjects.includes(s));
  for (const s of [...trainSubjects, ...testSubjects])
    if (!subjects.includes(s))
      fail(`no subject "${s}" in ${corpora.join(', ')} (has ${subjects.join(', ')})`);
  // Held-out subjects are scored per corpus: the first corpus' (e.g. s3 of the default voices) as
  // `heldOut`, every other corpus' (e.g. a held-out voice family) under `heldOutVoices`.
  const groups = corpora
    .map((dir) => testSubjects.filter((s) => dirs.get(s) === dir))
    .filter((g) => g.length > 0);
  const evaluateGroups = async (model: PhoneModel) => {
    const out: { subjects: string[]; clean: Record<string, unknown>; augmented: Record<string, unknown> }[] =
      [];
    for (const g of groups) {
      const clean = await evaluateHeldOut(model, dirs, g, maxEpisodes, cache, false, log);
      const augmented = await evaluateHeldOut(model, dirs, g, maxEpisodes, cache, true, log);
      out.push({ subjects: g, clean, augmented });
    }
    return {
      heldOut: out[0]?.clean ?? null,
      heldOutAugmented: out[0]?.augmented ?? null,
      ...(out.length > 1 ? { heldOutVoices: out.slice(1) } : {}),
    };
  };

  if (values.evaluate) {
    // Only measure an existing model (e.g. the shipped one) on the held-out subjects.
    const model = await loadPhoneModelFile(values.evaluate as string);
    const metrics = await evaluateGroups(model);
    console.log(JSON.stringify({ model: values.evaluate, ...metrics }, null, 1));
    await model.classifier.release();
    return;
  }
  let init: PhoneTrainOptions['init'];
  let initHidden: number[] | undefined;
  if (values.init) {
    const file = values.init as string;
    const base = await loadPhoneModelFile(file);
    await base.classifier.release();
    const { mlpFromOnnx } = await import('../transcription/onnx-export.ts');
    init = {
      mlp: mlpFromOnnx(new Uint8Array(await readFile(file)), file),
      featureMean: base.sidecar.featureMean,
      featureSd: base.sidecar.featureSd,
    };
    initHidden = base.sidecar.hidden;
    Object.assign(featureOptions, base.sidecar.featureOptions ?? {});
  }
  const learningRate =
    values['learning-rate'] === undefined ? undefined : Number(values['learning-rate'] as string);
  if (learningRate !== undefined && !(learningRate > 0)) fail('--learning-rate must be a number > 0');
  const t0 = performance.now();
  log(
    `train:phones: training on ${trainSubjects.join(',')} of ${corpora.join(', ')} (seed ${seed}); held out: ${testSubjects.join(',') || 'none'}`,
  );
  const train = await readPrepared(dirs, trainSubjects, maxEpisodes, log, {
    cache,
    augmentCopies,
    seed,
    featureOptions,
  });
  train.audios.clear();
  const trained = trainPhoneModel(train.prepared, {
    seed,
    epochs,
    hidden: initHidden ?? hidden,
    init,
    ...(learningRate === undefined ? {} : { learningRate }),
    frameStride: stride,
    featureOptions,
    audioAugmentation:
      augmentCopies > 0
        ? {
            copiesPerEpisode: augmentCopies,
            recipe: 'src/transcription/augment-audio.ts',
            ...DEFAULT_AUGMENT,
          }
        : null,
    onProgress: log,
  });
  const onnx = mlpToOnnx(trained.mlp);
  const trainSeconds = (performance.now() - t0) / 1000;
  log(`trained in ${trainSeconds.toFixed(1)} s; ONNX ${onnx.length} bytes`);

  const model = await loadPhoneModel(onnx, serializeSidecar(trained.sidecar));
  // The shipped runtime must be the trained network: ORT vs the TS forward pass on real features.
  {
    const e = train.prepared[0];
    const { stackAll } = await import('../transcription/frame-features.ts');
    const x = stackAll(e.base);
    const s = trained.sidecar;
    for (let i = 0; i < e.base.nFrames; i++)
      for (let j = 0; j < s.inputDim; j++)
        x[i * s.inputDim + j] = (x[i * s.inputDim + j] - s.featureMean[j]) / s.featureSd[j];
    const a = mlpForward(trained.mlp, x, e.base.nFrames);
    const b = await model.classifier.predict(x, e.base.nFrames);
    let maxErr = 0;
    for (let i = 0; i < a.length; i++) maxErr = Math.max(maxErr, Math.abs(a[i] - b[i]));
    log(
      `ORT vs TS forward pass on ${e.episode.subject}/${e.episode.id}: max |diff| ${maxErr.toExponential(2)}`,
    );
  }

  const heldOutMetrics = await evaluateGroups(model);
  const sidecar = {
    ...trained.sidecar,
    training: {
      ...(trained.sidecar.training as object),
      corpus:
        corpora.length === 1
          ? await corpusIdentity(corpora[0])
          : await Promise.all(corpora.map(corpusIdentity)),
      trainSubjects,
      fineTunedFrom: values.init ?? null,
      seconds: trainSeconds,
    },
    metrics: { validation: trained.validation, ...heldOutMetrics },
  };
  await mkdir(path.dirname(out) || '.', { recursive: true });
  await writeFile(out, onnx);
  await writeFile(sidecarPathOf(out), serializeSidecar(sidecar));
  await model.classifier.release();
  log(`wrote ${out} (${onnx.length} bytes) and ${sidecarPathOf(out)}`);
}

main().catch((e) => {
  console.error(`train:phones: ${(e as Error).message}`);
  process.exit(1);
});

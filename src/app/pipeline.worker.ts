/// <reference lib="webworker" />
/**
 * The page's pipeline, off the main thread: pitch and energy (src/analysis), pseudo-phoneme
 * transcription (src/transcription, onnxruntime-web loaded on first use), motion synthesis with
 * the bundled models (src/synthesis) and the face track (src/face).
 */
import {
  type AnalysisCheck,
  type AnalysisRecord,
  checkAnalysisRecord,
  warnIfStale,
} from '../analysis/analysis-record.ts';
import { extractFeatures } from '../analysis/features.ts';
import type { AudioData, AudioFeatures, PhoneSegment } from '../core/types.ts';
import { synthesizeFace } from '../face/synthesize-face.ts';
import { type Bundle, MODEL_TYPES, parseBundle } from '../models/bundle.ts';
import { synthesize } from '../synthesis/synthesize.ts';
import { phoneAnalysisRecord } from '../transcription/frame-features.ts';
import type { PhoneModel } from '../transcription/phone-model.ts';
import { bundleUrls, phoneModelUrls, urlOf } from './optional-parts.ts';
import type {
  AnalysisResult,
  ModelChoice,
  PipelineStatus,
  TakeResult,
  WorkerRequest,
  WorkerResponse,
} from './pipeline-messages.ts';

declare const self: DedicatedWorkerGlobalScope;

const post = (m: WorkerResponse, transfer: Transferable[] = []): void => self.postMessage(m, transfer);

type BundleState = { bundle: Bundle; info: string } | { error: string };
let bundlePromise: Promise<BundleState> | null = null;
function bundle(): Promise<BundleState> {
  bundlePromise ??= (async () => {
    const url = urlOf(bundleUrls, 'default.json');
    if (!url) return { error: 'models/default.json is not in this build (no trained models shipped yet)' };
    return loadBundleText(await (await fetch(url)).text(), 'models/default.json');
  })();
  return bundlePromise;
}

/**
 * What the page says about a model's analysis settings (analysis-record.ts), after the file's name:
 * nothing when they match.
 */
function analysisNote(message: string, check: AnalysisCheck, name: string): string {
  if (check.status !== 'differs') return 'analysis settings not recorded, not checked';
  return `warning: ${message.startsWith(`${name} `) ? message.slice(name.length + 1) : message}`;
}

function loadBundleText(text: string, name: string): BundleState {
  try {
    const notes: string[] = [];
    const bundle = parseBundle(text, name, { onWarning: (m, c) => notes.push(analysisNote(m, c, name)) });
    return { bundle, info: [`${name} (${(text.length / 1024).toFixed(0)} kB)`, ...notes].join('; ') };
  } catch (e) {
    return { error: `${name} rejected: ${(e as Error).message}` };
  }
}

let phoneModelPromise: Promise<PhoneModel | { error: string }> | null = null;
function phoneModel() {
  phoneModelPromise ??= (async () => {
    const onnx = urlOf(phoneModelUrls, 'phones.onnx');
    const side = urlOf(phoneModelUrls, 'phones.json');
    if (!onnx || !side)
      return { error: 'models/phones.onnx is not in this build (transcription model not trained yet)' };
    const [{ loadOrt }, { loadPhoneModel }] = await Promise.all([
      import('./ort-loader.ts'),
      import('../transcription/phone-model.ts'),
    ]);
    const [bytes, sidecar] = await Promise.all([
      fetch(onnx).then((r) => r.arrayBuffer()),
      fetch(side).then((r) => r.text()),
    ]);
    try {
      return await loadPhoneModel(new Uint8Array(bytes), sidecar, {
        ort: await loadOrt(),
        sidecarName: 'models/phones.json',
        onWarning: warnIfStale,
      });
    } catch (e) {
      return { error: `phone model failed to load: ${(e as Error).message}` };
    }
  })();
  return phoneModelPromise;
}

/** The phone model's analysis settings against this code's, read from its sidecar before the model loads. */
let phoneNotePromise: Promise<string | null> | null = null;
function phoneModelNote(): Promise<string | null> {
  phoneNotePromise ??= (async () => {
    const side = urlOf(phoneModelUrls, 'phones.json');
    if (!side) return null;
    try {
      const json = (await (await fetch(side)).json()) as { analysis?: AnalysisRecord };
      const name = 'models/phones.json';
      const c = checkAnalysisRecord(json.analysis, phoneAnalysisRecord(), name, 'analysis', 'retrain it');
      return c.message === null ? null : `${name}: ${analysisNote(c.message, c, name)}`;
    } catch {
      return null; // A broken sidecar is reported when the model loads.
    }
  })();
  return phoneNotePromise;
}

async function status(): Promise<PipelineStatus> {
  const b = await bundle();
  const hasPhones =
    urlOf(phoneModelUrls, 'phones.onnx') !== null && urlOf(phoneModelUrls, 'phones.json') !== null;
  const phoneNote = hasPhones ? await phoneModelNote() : null;
  return {
    analysis: { ok: true },
    synthesis: 'error' in b ? { ok: false, note: b.error } : { ok: true },
    transcription: hasPhones
      ? { ok: true }
      : { ok: false, note: 'automatic transcription needs models/phones.onnx, not in this build yet' },
    models: 'error' in b ? [] : [...MODEL_TYPES],
    bundleInfo: 'info' in b ? [b.info, ...(phoneNote ? [phoneNote] : [])].join('; ') : undefined,
  };
}

async function analyze(
  id: number,
  audio: AudioData,
  given: PhoneSegment[] | undefined,
  name: string,
): Promise<AnalysisResult> {
  post({ type: 'progress', id, stage: 'pitch and energy', fraction: 0.1 });
  const features = extractFeatures(audio);
  const duration = audio.channels[0].length / audio.sampleRate;
  if (given) return { features, phones: given, phonesSource: given.length > 0 ? 'given' : 'none', duration };
  post({ type: 'progress', id, stage: 'transcribing phones', fraction: 0.5 });
  const model = await phoneModel();
  if ('error' in model) throw new Error(model.error);
  const { lowConfidenceStretches, transcribeDetailed } = await import('../transcription/transcribe.ts');
  const d = await transcribeDetailed(audio, model, { acoustic: features, name });
  return {
    features,
    phones: d.segments,
    phonesSource: 'transcribed',
    duration,
    phoneConfidence: d.scores.map((s) => s.confidence),
    lowConfidence: lowConfidenceStretches(d.frameConfidence),
  };
}

async function take(
  id: number,
  phones: PhoneSegment[],
  features: AudioFeatures | null,
  model: ModelChoice,
  seed: number,
  duration: number,
  expressiveness = 1,
): Promise<TakeResult> {
  post({ type: 'progress', id, stage: `synthesizing (${model.toUpperCase()})`, fraction: 0.8 });
  const b = await bundle();
  if ('error' in b) throw new Error(b.error);
  const motion = synthesize(
    b.bundle,
    { phones, features: features ?? undefined },
    {
      model,
      seed,
      expressiveness,
    },
  );
  return { motion, face: face(phones, features, seed, duration) };
}

function face(phones: PhoneSegment[], features: AudioFeatures | null, seed: number, duration: number) {
  return synthesizeFace(phones, {
    seed,
    duration,
    energyDb: features?.energyDb,
    energyFps: features?.fps,
  });
}

self.onmessage = async (ev: MessageEvent<WorkerRequest>) => {
  const req = ev.data;
  try {
    let result: unknown;
    if (req.type === 'status') result = await status();
    else if (req.type === 'bundle') {
      const b = loadBundleText(req.text, req.name);
      if ('error' in b) throw new Error(b.error);
      bundlePromise = Promise.resolve(b);
      result = await status();
    } else if (req.type === 'analyze') result = await analyze(req.id, req.audio, req.phones, req.name);
    else if (req.type === 'synthesize')
      result = await take(
        req.id,
        req.phones,
        req.features,
        req.model,
        req.seed,
        req.duration,
        req.expressiveness,
      );
    else if (req.type === 'face') result = face(req.phones, req.features, req.seed, req.duration);
    post({ type: 'result', id: req.id, result });
  } catch (e) {
    post({ type: 'error', id: req.id, message: (e as Error).message ?? String(e) });
  }
};

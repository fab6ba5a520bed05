/**
 * The shipped models as bundler assets: `new URL(..., import.meta.url)` is how Vite, webpack 5,
 * Parcel and esbuild emit a package's files, so they are served by the app itself (no network
 * beyond its own origin). Pass other URLs to use other models.
 */
import { warnIfStale } from '../analysis/analysis-record.ts';
import { type Bundle, parseBundle } from '../models/bundle.ts';
import type { OrtModule } from '../transcription/classifier.ts';
import { loadPhoneModel, type PhoneModel } from '../transcription/phone-model.ts';

/** URLs of the shipped model files (as the bundler emits them). */
export function defaultModelUrls(): { bundle: URL; phones: URL; phonesSidecar: URL } {
  return {
    bundle: new URL('../../models/default.json', import.meta.url),
    phones: new URL('../../models/phones.onnx', import.meta.url),
    phonesSidecar: new URL('../../models/phones.json', import.meta.url),
  };
}

async function fetchOk(url: string | URL): Promise<Response> {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${String(url)}: HTTP ${r.status} ${r.statusText}`);
  return r;
}

/**
 * Fetches and validates a model bundle (default: the shipped models/default.json); analysis settings
 * that differ from this code's are a console warning.
 */
export async function loadBundle(url: string | URL = defaultModelUrls().bundle): Promise<Bundle> {
  return parseBundle(await (await fetchOk(url)).text(), String(url), { onWarning: warnIfStale });
}

/**
 * onnxruntime-web's CPU (WASM) build, single-threaded: it needs no cross-origin isolation and
 * finds its .wasm next to itself in every bundler we tried.
 */
export async function loadOrtWasm(): Promise<OrtModule> {
  const ort = (await import('onnxruntime-web/wasm')) as unknown as OrtModule;
  ort.env.wasm.numThreads = 1;
  return ort;
}

export interface PhoneModelUrls {
  /** Default: the shipped models/phones.onnx. */
  onnx?: string | URL;
  /** Default: the shipped models/phones.json. */
  sidecar?: string | URL;
  /** An onnxruntime-web module (default: loadOrtWasm()). */
  ort?: OrtModule;
}

/** Fetches the pseudo-phoneme recognizer (default: the shipped one). */
export async function loadPhoneModelFromUrl(options: PhoneModelUrls = {}): Promise<PhoneModel> {
  const urls = defaultModelUrls();
  const onnx = options.onnx ?? urls.phones;
  const sidecar = options.sidecar ?? urls.phonesSidecar;
  const [bytes, text, ort] = await Promise.all([
    fetchOk(onnx).then((r) => r.arrayBuffer()),
    fetchOk(sidecar).then((r) => r.text()),
    options.ort ?? loadOrtWasm(),
  ]);
  return loadPhoneModel(new Uint8Array(bytes), text, {
    ort,
    onnxName: String(onnx),
    sidecarName: String(sidecar),
    onWarning: warnIfStale,
  });
}

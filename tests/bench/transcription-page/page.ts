/**
 * The transcription in a browser page, timed by tests/bench/browser-transcription.bench.ts: the
 * shipped phone model through the page's own onnxruntime-web loader (CPU WASM, one thread, as the
 * demo), and the library's transcribe path as the demo's pipeline worker calls it (pitch and
 * energy already analysed). Exposes `transcriptionBench(wavUrl, seconds, runs)` on globalThis.
 */
import onnxUrl from '../../../models/phones.onnx?url';
import sidecarUrl from '../../../models/phones.json?url';
import { loadOrt } from '../../../src/app/ort-loader.ts';
import { extractFeatures } from '../../../src/analysis/features.ts';
import { decodeWav } from '../../../src/formats/wav.ts';
import { decodeSegments } from '../../../src/transcription/duration-viterbi.ts';
import { baseFeatures, stackAll } from '../../../src/transcription/frame-features.ts';
import { loadPhoneModel } from '../../../src/transcription/phone-model.ts';
import { transcribeDetailed } from '../../../src/transcription/transcribe.ts';

export interface PageRuns {
  /** transcribeDetailed with the pitch and energy given, ms per run (after a warm-up run). */
  transcribe: number[];
  /** Its parts alone, one run each after the warm-up: log-mel + base features, ONNX on all frames, decode. */
  frontEnd: number;
  classifier: number;
  decode: number;
  /** The pitch and energy analysis (extractFeatures) of the same audio, once. */
  pitchEnergy: number;
  segments: number;
  sampleRate: number;
  crossOriginIsolated: boolean;
}

async function transcriptionBench(wavUrl: string, seconds: number, runs: number): Promise<PageRuns> {
  const src = decodeWav(new Uint8Array(await (await fetch(wavUrl)).arrayBuffer()), wavUrl);
  const fs = src.sampleRate;
  const n = Math.round(seconds * fs);
  const x = new Float32Array(n);
  const mono = src.channels[0];
  for (let i = 0; i < n; i++) x[i] = mono[i % mono.length];
  const audio = { sampleRate: fs, channels: [x] };
  const [bytes, sidecar] = await Promise.all([
    fetch(onnxUrl).then((r) => r.arrayBuffer()),
    fetch(sidecarUrl).then((r) => r.text()),
  ]);
  const model = await loadPhoneModel(new Uint8Array(bytes), sidecar, { ort: await loadOrt() });
  let t0 = performance.now();
  const acoustic = extractFeatures(audio);
  const pitchEnergy = performance.now() - t0;
  let detail = await transcribeDetailed(audio, model, { acoustic }); // warm-up (JIT, ORT session)
  const transcribe: number[] = [];
  for (let r = 0; r < runs; r++) {
    t0 = performance.now();
    detail = await transcribeDetailed(audio, model, { acoustic });
    transcribe.push(performance.now() - t0);
  }
  t0 = performance.now();
  const base = baseFeatures(audio, acoustic, model.sidecar.featureOptions);
  const frontEnd = performance.now() - t0;
  const input = stackAll(base);
  t0 = performance.now();
  const post = await model.classifier.predict(input, base.nFrames);
  const classifier = performance.now() - t0;
  t0 = performance.now();
  decodeSegments(post, base.nFrames, model.sidecar.segmentModel, model.sidecar.decode);
  const decode = performance.now() - t0;
  await model.classifier.release();
  return {
    transcribe,
    frontEnd,
    classifier,
    decode,
    pitchEnergy,
    segments: detail.segments.length,
    sampleRate: fs,
    crossOriginIsolated: globalThis.crossOriginIsolated === true,
  };
}

(globalThis as unknown as { transcriptionBench: typeof transcriptionBench }).transcriptionBench =
  transcriptionBench;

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
import { logMelSpectrogram } from '../../../src/transcription/log-mel.ts';
import { logMelKernelAvailable } from '../../../src/transcription/log-mel-kernel.ts';
import { loadPhoneModel } from '../../../src/transcription/phone-model.ts';
import { transcribeDetailed } from '../../../src/transcription/transcribe.ts';

export interface PageRuns {
  /** transcribeDetailed with the pitch and energy given, ms per run (after a warm-up run). */
  transcribe: number[];
  /** Its parts alone, the fastest of `runs` each: log-mel + base features, ONNX on all frames, decode. */
  frontEnd: number;
  /** The log-mel spectrogram alone (part of frontEnd). */
  logMel: number;
  classifier: number;
  decode: number;
  /** The pitch and energy analysis (extractFeatures) of the same audio, once. */
  pitchEnergy: number;
  segments: number;
  sampleRate: number;
  crossOriginIsolated: boolean;
  /** Whether the log-mel WebAssembly kernel ran (else its JS fallback). */
  kernel: boolean;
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
  // The parts alone, the fastest of `runs` each (the least disturbed by other work on the machine).
  const fastest = async <T>(f: () => T | Promise<T>): Promise<{ ms: number; value: T }> => {
    let ms = Number.POSITIVE_INFINITY;
    let value: T | undefined;
    for (let r = 0; r < runs; r++) {
      const t = performance.now();
      value = await f();
      ms = Math.min(ms, performance.now() - t);
    }
    return { ms, value: value as T };
  };
  const base = await fastest(() => baseFeatures(audio, acoustic, model.sidecar.featureOptions));
  const logMel = await fastest(() => logMelSpectrogram(x, fs, { floorDb: -30 }));
  const input = stackAll(base.value);
  const T = base.value.nFrames;
  const post = await fastest(() => model.classifier.predict(input, T));
  const s = model.sidecar;
  const decode = await fastest(() => decodeSegments(post.value, T, s.segmentModel, s.decode));
  await model.classifier.release();
  return {
    transcribe,
    frontEnd: base.ms,
    logMel: logMel.ms,
    classifier: post.ms,
    decode: decode.ms,
    pitchEnergy,
    segments: detail.segments.length,
    sampleRate: fs,
    crossOriginIsolated: globalThis.crossOriginIsolated === true,
    kernel: logMelKernelAvailable(),
  };
}

(globalThis as unknown as { transcriptionBench: typeof transcriptionBench }).transcriptionBench =
  transcriptionBench;

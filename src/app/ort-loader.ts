import mjsUrl from 'onnxruntime-web/ort-wasm-simd-threaded.mjs?url';
import wasmUrl from 'onnxruntime-web/ort-wasm-simd-threaded.wasm?url';
import type { OrtModule } from '../transcription/classifier.ts';

/**
 * onnxruntime-web, CPU (WASM) build only, loaded on first use with explicit glue/wasm URLs
 * (../shared/toolchain.md 3: default paths hang with threads; the dev server refuses public/ copies).
 */
export async function loadOrt(): Promise<OrtModule> {
  const ort = (await import('onnxruntime-web/wasm')) as unknown as OrtModule;
  ort.env.wasm.wasmPaths = { mjs: mjsUrl, wasm: wasmUrl };
  ort.env.wasm.numThreads = 1;
  return ort;
}

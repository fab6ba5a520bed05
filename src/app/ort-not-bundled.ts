/**
 * Stands in for the bare `onnxruntime-web` import in the page build (vite.config.ts aliases it here).
 * The page always hands the transcriber the CPU-only WASM build (ort-loader.ts); without this alias
 * the fallback `import('onnxruntime-web')` in src/transcription/classifier.ts, which Node needs, made
 * Vite ship the 29.5 MB WebGPU/JSEP wasm and a second ORT bundle that nothing loads.
 */
throw new Error(
  "onnxruntime-web's default build is not bundled in the page: pass `ort` from src/app/ort-loader.ts",
);

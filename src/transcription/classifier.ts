/**
 * Runs the exported frame classifier with onnxruntime-web (WASM execution provider).
 *
 * onnxruntime-web is imported lazily, so nothing loads until the first transcription. In Node
 * and Vitest the default `import('onnxruntime-web')` resolves to its Node build; a page that
 * wants the smaller CPU-only WASM passes `ort: await import('onnxruntime-web/wasm')` (and sets
 * ort.env.wasm.wasmPaths as ../shared/toolchain.md 3 describes).
 */
import type * as OrtTypes from 'onnxruntime-web';
import { ONNX_INPUT, ONNX_OUTPUT } from './onnx-names.ts';

export type OrtModule = typeof OrtTypes;

export interface FrameClassifier {
  readonly nIn: number;
  readonly nClasses: number;
  /** Class probabilities, n x nClasses, for n x nIn normalised inputs. */
  predict(x: Float32Array, n: number): Promise<Float32Array>;
  release(): Promise<void>;
}

export interface ClassifierOptions {
  ort?: OrtModule;
  /** Rows per ORT run (bounds the memory of one call). */
  chunkRows?: number;
}

export async function createOnnxClassifier(
  onnxBytes: Uint8Array,
  nIn: number,
  nClasses: number,
  options: ClassifierOptions = {},
): Promise<FrameClassifier> {
  const ort = options.ort ?? ((await import('onnxruntime-web')) as OrtModule);
  const session = await ort.InferenceSession.create(onnxBytes, {
    executionProviders: ['wasm'],
    graphOptimizationLevel: 'all',
  });
  const chunk = options.chunkRows ?? 8192;
  return {
    nIn,
    nClasses,
    async predict(x: Float32Array, n: number): Promise<Float32Array> {
      const out = new Float32Array(n * nClasses);
      for (let s = 0; s < n; s += chunk) {
        const m = Math.min(chunk, n - s);
        const input = new ort.Tensor('float32', x.subarray(s * nIn, (s + m) * nIn), [m, nIn]);
        const result = await session.run({ [ONNX_INPUT]: input });
        const probs = result[ONNX_OUTPUT];
        out.set(probs.data as Float32Array, s * nClasses);
        input.dispose?.();
        probs.dispose?.();
      }
      return out;
    },
    async release(): Promise<void> {
      await session.release();
    },
  };
}

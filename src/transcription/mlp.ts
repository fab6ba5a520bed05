/**
 * A small multi-layer perceptron: dense layers with ReLU between them and a softmax at the end.
 * Weights are stored as ONNX MatMul expects them: W is [in x out] row-major, y = x W + b.
 * This TS forward pass is the reference the ONNX export is tested against, and the trainer's.
 */
import type { Rng } from '../core/prng.ts';

export interface DenseLayer {
  nIn: number;
  nOut: number;
  /** nIn x nOut, row-major. */
  w: Float32Array;
  b: Float32Array;
}

export interface Mlp {
  layers: DenseLayer[];
}

/** He-initialised MLP with the given layer sizes, e.g. [182, 64, 64, 12]. */
export function initMlp(sizes: readonly number[], rng: Rng): Mlp {
  const layers: DenseLayer[] = [];
  for (let l = 0; l + 1 < sizes.length; l++) {
    const nIn = sizes[l];
    const nOut = sizes[l + 1];
    const sd = Math.sqrt(2 / nIn);
    const w = new Float32Array(nIn * nOut);
    for (let i = 0; i < w.length; i++) w[i] = rng.normal(0, sd);
    layers.push({ nIn, nOut, w, b: new Float32Array(nOut) });
  }
  return { layers };
}

export function mlpSizes(mlp: Mlp): number[] {
  return [mlp.layers[0].nIn, ...mlp.layers.map((l) => l.nOut)];
}

/** y[n x nOut] = x[n x nIn] W + b, optionally ReLU. */
export function dense(
  layer: DenseLayer,
  x: Float32Array,
  n: number,
  relu: boolean,
  y?: Float32Array,
): Float32Array {
  const { nIn, nOut, w, b } = layer;
  const out = y ?? new Float32Array(n * nOut);
  for (let i = 0; i < n; i++) {
    const yo = i * nOut;
    for (let j = 0; j < nOut; j++) out[yo + j] = b[j];
    const xo = i * nIn;
    for (let k = 0; k < nIn; k++) {
      const xv = x[xo + k];
      if (xv === 0) continue;
      const wo = k * nOut;
      for (let j = 0; j < nOut; j++) out[yo + j] += xv * w[wo + j];
    }
    if (relu) for (let j = 0; j < nOut; j++) if (out[yo + j] < 0) out[yo + j] = 0;
  }
  return out;
}

/** Row-wise softmax in place (numerically stable). */
export function softmaxRows(z: Float32Array, n: number, k: number): Float32Array {
  for (let i = 0; i < n; i++) {
    const o = i * k;
    let m = Number.NEGATIVE_INFINITY;
    for (let j = 0; j < k; j++) m = Math.max(m, z[o + j]);
    let s = 0;
    for (let j = 0; j < k; j++) {
      const e = Math.exp(z[o + j] - m);
      z[o + j] = e;
      s += e;
    }
    for (let j = 0; j < k; j++) z[o + j] /= s;
  }
  return z;
}

/** Class probabilities, n x nClasses. */
export function mlpForward(mlp: Mlp, x: Float32Array, n: number): Float32Array {
  let h = x;
  mlp.layers.forEach((layer, l) => {
    h = dense(layer, h, n, l + 1 < mlp.layers.length);
  });
  return softmaxRows(h, n, mlp.layers[mlp.layers.length - 1].nOut);
}

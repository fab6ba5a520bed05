import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import { createOnnxClassifier } from '../../src/transcription/classifier.ts';
import { initMlp, mlpForward } from '../../src/transcription/mlp.ts';
import { mlpFromOnnx, mlpToOnnx } from '../../src/transcription/onnx-export.ts';

describe('ONNX export of the frame MLP', () => {
  it('reads back the weights it wrote (fine-tuning starts from the shipped network)', () => {
    const mlp = initMlp([13, 9, 5], new Rng(3));
    const back = mlpFromOnnx(mlpToOnnx(mlp));
    expect(back.layers.map((l) => [l.nIn, l.nOut])).toEqual([
      [13, 9],
      [9, 5],
    ]);
    back.layers.forEach((l, i) => {
      expect(Array.from(l.w)).toEqual(Array.from(mlp.layers[i].w));
      expect(Array.from(l.b)).toEqual(Array.from(mlp.layers[i].b));
    });
    expect(() => mlpFromOnnx(new Uint8Array([1, 2, 3]), 'x.onnx')).toThrow(/x\.onnx/);
  });

  it('onnxruntime-web gives the TS forward pass to ~1e-6 on random weights and inputs', async () => {
    const rng = new Rng(7);
    const mlp = initMlp([13, 9, 7, 5], rng);
    for (const l of mlp.layers) for (let i = 0; i < l.b.length; i++) l.b[i] = rng.normal(0, 0.5);
    const n = 37;
    const x = new Float32Array(n * 13);
    for (let i = 0; i < x.length; i++) x[i] = rng.normal(0, 2);
    const ref = mlpForward(mlp, x, n);
    const clf = await createOnnxClassifier(mlpToOnnx(mlp), 13, 5, { chunkRows: 16 });
    const got = await clf.predict(x, n);
    await clf.release();
    expect(got.length).toBe(ref.length);
    let maxErr = 0;
    for (let i = 0; i < ref.length; i++) maxErr = Math.max(maxErr, Math.abs(got[i] - ref[i]));
    expect(maxErr).toBeLessThan(2e-6);
    // Rows are distributions and not all alike (the check could fail on a broken graph).
    for (let i = 0; i < n; i++) {
      let s = 0;
      for (let j = 0; j < 5; j++) s += got[i * 5 + j];
      expect(s).toBeCloseTo(1, 5);
    }
    expect(Math.abs(got[0] - got[5]) + Math.abs(got[1] - got[6])).toBeGreaterThan(1e-3);
  });
});

/** Every shipped WebAssembly kernel is its AssemblyScript source compiled with the pinned compiler, and loads. */
import { expect, it } from 'vitest';
import { compileKernel, KERNELS, shippedKernel } from '../../src/core/node/wasm-build.ts';
import { instantiateKernel } from '../../src/core/wasm-kernel.ts';

it('the shipped bytes are the sources compiled, and each kernel instantiates', async () => {
  expect(KERNELS.map((k) => k.name)).toEqual(['samplers', 'log-mel', 'viterbi', 'voice', 'train']);
  for (const k of KERNELS) {
    const built = await compileKernel(k);
    expect(Buffer.from(built).equals(Buffer.from(shippedKernel(k))), k.name).toBe(true);
    // Small enough to compile synchronously anywhere it is loaded.
    expect(built.length, k.name).toBeLessThan(16_384);
    expect(instantiateKernel(k.name, Buffer.from(built).toString('base64')), k.name).not.toBeNull();
  }
}, 120_000);

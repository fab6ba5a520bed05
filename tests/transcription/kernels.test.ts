import { describe, expect, it } from 'vitest';
import {
  compileKernel,
  shippedKernel,
  TRANSCRIPTION_KERNELS,
} from '../../src/transcription/wasm/node/build-kernels.ts';

describe('transcription WebAssembly kernels', () => {
  it('the shipped bytes are their AssemblyScript sources compiled', async () => {
    for (const k of TRANSCRIPTION_KERNELS) {
      const built = await compileKernel(k);
      expect(Buffer.from(built).equals(Buffer.from(shippedKernel(k))), k.name).toBe(true);
    }
  });
});

/**
 * The project's WebAssembly kernels (samplers, log-mel, Viterbi) ship as base64 strings built from
 * AssemblyScript (core/node/wasm-build.ts), so nothing is fetched at run time. One instantiation for all:
 * synchronous, with the host's Math.exp and an abort that throws, and null where WebAssembly cannot run
 * (a CSP that forbids it, no SIMD, a browser main thread that compiles only small modules synchronously):
 * every caller then runs its JS loop, which computes the same bits.
 */

/** base64 -> bytes (atob exists in Node, workers and pages). */
function decode(base64: string): Uint8Array<ArrayBuffer> {
  const bin = atob(base64);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

/** The kernel's exports, or null when it cannot be instantiated here. */
export function instantiateKernel<E>(name: string, base64: string): E | null {
  try {
    const module = new WebAssembly.Module(decode(base64));
    const instance = new WebAssembly.Instance(module, {
      env: {
        exp: Math.exp,
        abort: () => {
          throw new Error(`${name} kernel aborted`);
        },
      },
    });
    return instance.exports as unknown as E;
  } catch {
    return null;
  }
}

/**
 * Grows a kernel's memory to at least `bytes` (`have`: its current size, when the caller already knows
 * it: the buffer getter is a slow call). True when it grew, so views of the old buffer are stale.
 */
export function growMemory(
  memory: WebAssembly.Memory,
  bytes: number,
  have = memory.buffer.byteLength,
): boolean {
  if (bytes <= have) return false;
  memory.grow(Math.ceil((bytes - have) / 65536));
  return true;
}

/** Bump placement inside one block of a kernel's memory: addresses (from `origin`) of consecutive arrays, 16-byte aligned. */
export class Layout {
  bytes = 0;
  constructor(readonly origin = 0) {}
  take(bytes: number): number {
    const at = this.bytes;
    this.bytes = (at + bytes + 15) & ~15;
    return this.origin + at;
  }
}

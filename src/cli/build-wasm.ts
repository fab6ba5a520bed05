/**
 * `npm run build:wasm [-- name ...]`: compiles the WebAssembly kernels (all, or the named ones) into their
 * shipped base64 modules (core/node/wasm-build.ts).
 */
import { KERNELS, moduleFile, writeKernelModule } from '../core/node/wasm-build.ts';

const names = process.argv.slice(2);
const unknown = names.filter((n) => !KERNELS.some((k) => k.name === n));
if (unknown.length > 0) {
  console.error(
    `build:wasm: no kernel ${unknown.join(', ')} (kernels: ${KERNELS.map((k) => k.name).join(', ')})`,
  );
  process.exit(2);
}
for (const k of KERNELS)
  if (names.length === 0 || names.includes(k.name))
    console.log(`${moduleFile(k)}: ${await writeKernelModule(k)} bytes of WebAssembly`);

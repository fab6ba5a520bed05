/** `npm run build:wasm`: compiles every WebAssembly kernel into its shipped base64 module (core/node/wasm-build.ts). */
import { KERNELS, moduleFile, writeKernelModule } from '../core/node/wasm-build.ts';

for (const k of KERNELS) console.log(`${moduleFile(k)}: ${await writeKernelModule(k)} bytes of WebAssembly`);

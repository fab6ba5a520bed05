/** `npm run build:wasm`: compiles the samplers' WebAssembly kernels into src/models/wasm/samplers-wasm.ts. */
import { KERNEL_MODULE, writeKernelModule } from '../models/wasm/node/build-kernels.ts';

const bytes = await writeKernelModule();
console.log(`${KERNEL_MODULE}: ${bytes} bytes of WebAssembly`);

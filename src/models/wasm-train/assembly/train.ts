/**
 * AssemblyScript source of the training kernels (built by `npm run build:wasm` into ../train-wasm.ts):
 * line-for-line ports of the training's hot JS loops, the coupling's (coupling.ts) and the band fits'
 * (bands.ts). The same IEEE operations in the same order (WebAssembly never fuses or reorders floating
 * point) and fdlibm's exp and log as V8 computes them (core/wasm/assembly/fdlibm.ts), so the results are the JS loops' bit
 * for bit; WebAssembly reads its linear memory without the typed arrays' bounds and type checks, which is
 * where the time goes in JS. Addresses are byte offsets into the module's memory, laid out by the host
 * (../train-kernels.ts, ../coupling-kernels.ts, ../band-kernels.ts).
 */

export { conditionalFilter, loopFive } from './coupling';
export {
  forwardBackward,
  groupEmissions,
  lhmmStats,
  lhmmTrans,
  softmaxHess,
  softmaxSums,
  softmaxTrans,
  softmaxValueSum,
} from './bands';
import { fdExp, fdLog } from '../../../core/wasm/assembly/fdlibm';

export function exp(x: f64): f64 {
  return fdExp(x);
}

export function log(x: f64): f64 {
  return fdLog(x);
}

/** exp(d) for d = a - max(a): exp(0) is exactly 1, so the largest term needs no call. */

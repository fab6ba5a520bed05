import type { Rng } from '../../src/core/prng.ts';
import { compileTopology, flattenRows, samplePath } from '../../src/models/forward-backward.ts';
import type { LhmmParams } from '../../src/models/model-types.ts';

/** Draws one observation sequence from an LHMM. */
export function sampleLhmm(p: LhmmParams, T: number, rng: Rng): Float64Array {
  const topo = compileTopology(p.succ);
  const path = samplePath(topo, p.pi, T, flattenRows(topo, p.A), 0, rng);
  return Float64Array.from(path, (s) => rng.normal(p.means[s], p.sds[s]));
}

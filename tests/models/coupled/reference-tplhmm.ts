/**
 * Independent single-stream TPLHMM log-likelihood through the models helper's forward filter
 * (src/models/forward-backward.ts), used as the reference "sum of stream LLs" of algorithms.md 3.6 item 3.
 */
import { compileTopology, forwardFilter } from '../../../src/models/forward-backward.ts';
import type { TplhmmParams } from '../../../src/models/model-types.ts';

export function tplhmmLogLik(p: TplhmmParams, y: ArrayLike<number>, phi: ArrayLike<number>[] | null): number {
  const topo = compileTopology(p.succ);
  const T = y.length;
  const N = p.nStates;
  const logEmis = new Float64Array(T * N);
  for (let t = 0; t < T; t++)
    for (let j = 0; j < N; j++) {
      const z = (y[t] - p.means[j]) / p.sds[j];
      logEmis[t * N + j] = -0.5 * z * z - Math.log(p.sds[j]) - 0.5 * Math.log(2 * Math.PI);
    }
  const trans = new Float64Array(T * topo.nnz);
  for (let t = 1; t < T; t++)
    for (let i = 0; i < N; i++) {
      const logits = p.W[i].map((w) =>
        w.reduce((s, wf, f) => s + wf * (f === 0 ? 1 : phi ? phi[t][f] : 0), 0),
      );
      const mx = Math.max(...logits);
      const ex = logits.map((v) => Math.exp(v - mx));
      const z = ex.reduce((a, b) => a + b, 0);
      for (let k = 0; k < ex.length; k++) trans[t * topo.nnz + topo.rowStart[i] + k] = ex[k] / z;
    }
  return forwardFilter(topo, p.pi, logEmis, T, trans, topo.nnz).logLik;
}

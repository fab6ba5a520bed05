import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import { sineTemplate } from '../../src/models/emission-templates.ts';
import { compileTopology, samplePath } from '../../src/models/forward-backward.ts';
import { lhmmFromTemplate, lhmmLogLik, trainLhmm } from '../../src/models/loop-hmm.ts';
import type { TplhmmParams } from '../../src/models/model-types.ts';
import {
  type ContextSequence,
  tplhmmFromLhmm,
  tplhmmLogLik,
  tplhmmTransitions,
  trainTplhmm,
} from '../../src/models/tp-loop-hmm.ts';

const D = 2; // [1, z_energy]
const SLOPE = 2;

/** A TPLHMM whose self-transition logit rises with z_energy (slope +2) at every state. */
function truthModel(): TplhmmParams {
  const base = lhmmFromTemplate(sineTemplate(8, 7), -10, 10);
  const tp = tplhmmFromLhmm(base, D);
  tp.W = tp.succ.map((row) => row.map((_, k) => (k === 0 ? [0.5, SLOPE] : k === 1 ? [0, 0] : [-2.5, 0])));
  return tp;
}

function sample(p: TplhmmParams, n: number, T: number, rng: Rng): ContextSequence[] {
  const topo = compileTopology(p.succ);
  const out: ContextSequence[] = [];
  for (let r = 0; r < n; r++) {
    const phi = new Float64Array(T * D);
    let z = rng.normal();
    for (let t = 0; t < T; t++) {
      z = 0.97 * z + Math.sqrt(1 - 0.97 ** 2) * rng.normal(); // a slowly varying "energy"
      phi[t * D] = 1;
      phi[t * D + 1] = z;
    }
    const path = samplePath(topo, p.pi, T, tplhmmTransitions(p, topo, phi, T), topo.nnz, rng);
    out.push({ y: Float64Array.from(path, (s) => rng.normal(p.means[s], p.sds[s])), phi });
  }
  return out;
}

describe('TPLHMM (GEM)', () => {
  const truth = truthModel();
  const rng = new Rng(4);
  const train = sample(truth, 20, 500, rng);
  const test = sample(truth, 10, 500, rng);
  const lhmmInit = lhmmFromTemplate(sineTemplate(8, 7), -10, 10);
  const lhmm = trainLhmm(
    lhmmInit,
    train.map((s) => s.y),
    { maxIter: 200, tol: 1e-9 },
  );
  const init = tplhmmFromLhmm(lhmm.params, D);
  const fit = trainTplhmm(init, train, { maxIter: 40, tol: 1e-9 });

  it('starts exactly at the LHMM (first E-step LL = LHMM LL to 1e-9 relative)', () => {
    expect(Math.abs(fit.history[0] - lhmm.logLik) / Math.abs(lhmm.logLik)).toBeLessThan(1e-9);
    expect(
      Math.abs(
        tplhmmLogLik(init, train) -
          lhmmLogLik(
            lhmm.params,
            train.map((s) => s.y),
          ),
      ),
    ).toBeLessThan(1e-9 * Math.abs(lhmm.logLik));
  });

  it('never lowers the penalised GEM objective, and the likelihood never falls below its LHMM start', () => {
    // The M-step maximises LL - ridge (MAP-EM), so that objective is monotone; the LL itself may dip by
    // a hair between iterations, but LL_k >= objective_k >= objective_0 = LL_0 (the ridge is 0 at the start).
    const tolOf = (v: number) => 1e-9 * Math.abs(v);
    for (let k = 1; k < fit.objectiveHistory.length; k++) {
      expect(fit.objectiveHistory[k]).toBeGreaterThanOrEqual(
        fit.objectiveHistory[k - 1] - tolOf(fit.objectiveHistory[k]),
      );
      expect(fit.history[k]).toBeGreaterThanOrEqual(fit.objectiveHistory[k] - tolOf(fit.history[k]));
      expect(fit.history[k]).toBeGreaterThanOrEqual(fit.history[0]);
    }
    expect(fit.logLik).toBeGreaterThan(lhmm.logLik);
    expect(fit.iterations).toBeGreaterThan(2);
  });

  it('recovers the sign and size of the energy slope of the self-transition', () => {
    for (let i = 0; i < fit.params.nStates; i++) {
      const w = fit.params.W[i];
      const slope = w[0][1] - w[1][1]; // self minus next: invariant to a common shift
      expect(slope).toBeGreaterThan(SLOPE - 0.6);
      expect(slope).toBeLessThan(SLOPE + 0.6);
    }
  });

  it('beats the LHMM on held-out sequences', () => {
    const tp = tplhmmLogLik(fit.params, test);
    const lh = lhmmLogLik(
      lhmm.params,
      test.map((s) => s.y),
    );
    expect(tp).toBeGreaterThan(lh + 10);
  });

  it('keeps every transition row a distribution over succ(i) at every frame', () => {
    const topo = compileTopology(fit.params.succ);
    const A = tplhmmTransitions(fit.params, topo, test[0].phi, 500);
    for (let t = 0; t < 500; t += 37)
      for (let i = 0; i < topo.nStates; i++) {
        let s = 0;
        for (let e = topo.rowStart[i]; e < topo.rowStart[i + 1]; e++) s += A[t * topo.nnz + e];
        expect(Math.abs(s - 1)).toBeLessThan(1e-12);
      }
  });
});

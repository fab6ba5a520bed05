/** The coupled M-step: analytic gradient, L-BFGS, GEM monotonicity of exact EM (algorithms.md 2.6, 3.5). */
import { describe, expect, it } from 'vitest';
import { Rng } from '../../../src/core/prng.ts';
import { exactCoupledEM, initCoupled } from '../../../src/models/coupled-tplhmm.ts';
import { minimizeLbfgs } from '../../../src/models/coupled/lbfgs.ts';
import { ExampleBuilder, chainObjective, mStep, packChain } from '../../../src/models/coupled/mstep.ts';
import { compileCoupled, prepareSequence } from '../../../src/models/coupled/structure.ts';
import { exactPosterior } from '../../../src/models/coupled/exact-product.ts';
import { toyCoupled, toySequence } from './toy-models.ts';

function examplesFor(seed: number) {
  const params = toyCoupled(3, 4, 3, seed, 1);
  const m = compileCoupled(params);
  const seq = toySequence(params, 60, new Rng(seed + 1));
  const frames = prepareSequence(m, seq.obs, seq.phi);
  const b = new ExampleBuilder(m);
  exactPosterior(m, frames, b, 0);
  return { m, ex: b.build(), params };
}

describe('coupled M-step objective', () => {
  it('analytic gradient matches central finite differences', () => {
    const { m, ex } = examplesFor(31);
    const rng = new Rng(32);
    for (let c = 0; c < m.C; c++) {
      const opts = { lambdaW: 0.3, lambdaU: 0.7, W0: m.chains.map((ch) => ch.W.map(() => rng.normal())) };
      const x = packChain(m, c, false).map((v) => v + 0.5 * rng.normal());
      const g = new Float64Array(x.length);
      chainObjective(m, c, ex, x, g, opts);
      const scratch = new Float64Array(x.length);
      let worst = 0;
      for (let q = 0; q < x.length; q += 3) {
        const h = 1e-5;
        const xp = Float64Array.from(x);
        const xm = Float64Array.from(x);
        xp[q] += h;
        xm[q] -= h;
        const fd =
          (chainObjective(m, c, ex, xp, scratch, opts) - chainObjective(m, c, ex, xm, scratch, opts)) /
          (2 * h);
        worst = Math.max(worst, Math.abs(fd - g[q]) / (1 + Math.abs(fd)));
      }
      expect(worst).toBeLessThan(1e-6);
    }
  });

  it('the M-step lowers every chain objective and fixU leaves U untouched', () => {
    const { m, ex } = examplesFor(33);
    const W0 = m.chains.map((ch) => Float64Array.from(ch.W));
    const U0 = m.U.map((row) => row.map((u) => (u ? Float64Array.from(u) : null)));
    const res = mStep(m, ex, { lambdaW: 0.1, lambdaU: 1, W0, fixU: true });
    expect(res.after).toBeLessThan(res.before);
    for (let c = 0; c < m.C; c++)
      for (let d = 0; d < m.C; d++) if (U0[c][d]) expect(m.U[c][d]).toEqual(U0[c][d]);
    const res2 = mStep(m, ex, { lambdaW: 0.1, lambdaU: 1, W0 });
    expect(res2.after).toBeLessThan(res2.before);
  });
});

describe('L-BFGS', () => {
  it('minimises the Rosenbrock function', () => {
    const f = (x: Float64Array, g: Float64Array) => {
      const a = 1 - x[0];
      const b = x[1] - x[0] * x[0];
      g[0] = -2 * a - 400 * x[0] * b;
      g[1] = 200 * b;
      return a * a + 100 * b * b;
    };
    const r = minimizeLbfgs(f, Float64Array.from([-1.2, 1]), { maxIter: 200, gtol: 1e-9, ftol: 0 });
    expect(r.x[0]).toBeCloseTo(1, 5);
    expect(r.x[1]).toBeCloseTo(1, 5);
  });

  it('solves a ridge quadratic to its closed form', () => {
    const A = [
      [4, 1, 0],
      [1, 3, 0.5],
      [0, 0.5, 2],
    ];
    const b = [1, -2, 0.5];
    const f = (x: Float64Array, g: Float64Array) => {
      let v = 0;
      for (let i = 0; i < 3; i++) {
        let ax = 0;
        for (let j = 0; j < 3; j++) ax += A[i][j] * x[j];
        g[i] = ax - b[i];
        v += 0.5 * x[i] * ax - b[i] * x[i];
      }
      return v;
    };
    const r = minimizeLbfgs(f, new Float64Array(3), { gtol: 1e-12, ftol: 0, maxIter: 100 });
    // Check A x = b.
    for (let i = 0; i < 3; i++) expect(A[i].reduce((s, a, j) => s + a * r.x[j], 0)).toBeCloseTo(b[i], 8);
  });
});

describe('exact EM in the product space', () => {
  it('log-likelihood never decreases (GEM) and coupling raises it above the independent fit', () => {
    const truth = toyCoupled(2, 3, 2, 41, 1.5);
    const seqs = [toySequence(truth, 400, new Rng(42)), toySequence(truth, 400, new Rng(43))];
    const indep = exactCoupledEM(initCoupled(truth.chains), seqs, { iterations: 8, fixU: true });
    const coupled = exactCoupledEM(indep.params, seqs, { iterations: 8, lambdaU: 1 });
    for (const run of [indep, coupled])
      for (let k = 1; k < run.logLik.length; k++)
        expect(run.logLik[k]).toBeGreaterThanOrEqual(run.logLik[k - 1] - 1e-6 * Math.abs(run.logLik[k - 1]));
    expect(coupled.logLik.at(-1)!).toBeGreaterThan(indep.logLik.at(-1)! + 10);
  });
});

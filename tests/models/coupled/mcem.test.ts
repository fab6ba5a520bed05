/**
 * MCEM against exact EM on synthetic data from a known coupled model with strong U (algorithms.md
 * 3.6 items 2-4), and the U = 0 sanity run.
 */
import { describe, expect, it } from 'vitest';
import { Rng } from '../../../src/core/prng.ts';
import { chiSquareIndependence, contingency } from '../../../src/evaluation/stats/chi-square.ts';
import {
  type CoupledSequence,
  exactCoupledEM,
  exactCoupledPosterior,
  initCoupled,
  sampleCoupledStates,
  trainCoupled,
} from '../../../src/models/coupled-tplhmm.ts';
import type { CtplhmmParams } from '../../../src/models/model-types.ts';
import { centredU, corr, norm, toyCoupled, toySequence } from './toy-models.ts';

/** U[c][d] up to the row and column constants the likelihood cannot see (row: exactly; column: via W). */

function exactLL(p: CtplhmmParams, seqs: CoupledSequence[]): number {
  return seqs.reduce((s, q) => s + exactCoupledPosterior(p, q).logLik, 0);
}

describe('MCEM on data from a known coupled model (C = 2, N = 3, T = 3000)', () => {
  const truth = toyCoupled(2, 3, 2, 61, 2, 0.5);
  const rng = new Rng(62);
  const seqs = Array.from({ length: 3 }, () => toySequence(truth, 1000, rng));
  // The "trained TPLHMMs": exact EM with U held at 0 from perturbed weights.
  const start = initCoupled(truth.chains);
  for (const ch of start.chains) for (const row of ch.W) for (const w of row) w[0] += 0.5 * rng.normal();
  const tplhmm = exactCoupledEM(start, seqs, { iterations: 8, fixU: true }).params;
  const llIndep = exactLL(tplhmm, seqs);

  const trace: number[] = [];
  const mcem = trainCoupled(tplhmm, seqs, {
    iterations: 10,
    lambdaU: 1,
    rng: new Rng(63),
    tol: 0,
    onIteration: (_info, current) => {
      trace.push(exactLL(current(), seqs));
      return undefined;
    },
  });
  const exact = exactCoupledEM(tplhmm, seqs, { iterations: 20, lambdaU: 1 });
  const llMcem = exactLL(mcem.params, seqs);
  const llExact = exactLL(exact.params, seqs);

  it('exact LL at the MCEM parameters rises and ends within 0.1% of exact EM', () => {
    expect(trace.length).toBe(10);
    expect(trace[0]).toBeGreaterThan(llIndep);
    expect(trace.at(-1)!).toBeGreaterThan(trace[0]);
    expect(llMcem).toBeGreaterThan(llIndep + 100);
    expect(Math.abs(llMcem - llExact) / Math.abs(llExact)).toBeLessThan(1e-3);
  });

  it('recovers the coupling pattern and size', () => {
    for (const [c, d] of [
      [0, 1],
      [1, 0],
    ]) {
      const t = centredU(truth, c, d);
      const mc = centredU(mcem.params, c, d);
      const ex = centredU(exact.params, c, d);
      expect(corr(mc, t)).toBeGreaterThan(0.9);
      expect(corr(mc, ex)).toBeGreaterThan(0.97);
      expect(norm(mc) / norm(t)).toBeGreaterThan(0.6);
      expect(norm(mc) / norm(t)).toBeLessThan(1.4);
      for (let q = 0; q < t.length; q++)
        if (Math.abs(t[q]) > 1) expect(Math.sign(mc[q])).toBe(Math.sign(t[q]));
    }
  });

  it('sampling from the trained coupled model reproduces the data co-occurrence better than U = 0', () => {
    const T = 20000;
    const cramer = (s: ArrayLike<number>[]) =>
      chiSquareIndependence(
        contingency(
          Array.from(s[0]).filter((_, t) => t % 10 === 0),
          Array.from(s[1]).filter((_, t) => t % 10 === 0),
          3,
          3,
        ),
      ).cramersV;
    const vData = cramer(
      seqs
        .flatMap((q) => [q.states])
        .reduce(
          (acc, st) => [
            [...acc[0], ...st[0]],
            [...acc[1], ...st[1]],
          ],
          [[], []] as number[][],
        ),
    );
    const vCoupled = cramer(sampleCoupledStates(mcem.params, null, T, new Rng(64)));
    const vIndep = cramer(sampleCoupledStates(tplhmm, null, T, new Rng(64)));
    expect(Math.abs(vCoupled - vData)).toBeLessThan(Math.abs(vIndep - vData));
    expect(vCoupled).toBeGreaterThan(vIndep);
  });

  it('with U fixed at 0, MCEM stays the independent TPLHMMs', () => {
    const run = trainCoupled(tplhmm, seqs, { iterations: 3, rng: new Rng(65), fixU: true, tol: 0 });
    for (const row of run.params.U)
      for (const tab of row) for (const r of tab) for (const v of r) expect(v).toBe(0);
    // The TPLHMMs are at their own EM fixed point: MCEM moves them only by Monte Carlo noise.
    expect(Math.abs(exactLL(run.params, seqs) - llIndep) / Math.abs(llIndep)).toBeLessThan(2e-4);
  });
});

describe('MCEM with a per-entry ridge on W (the TPLHMM ridge kept in the coupled model)', () => {
  const truth = toyCoupled(2, 3, 2, 71, 2, 0.5);
  const rng = new Rng(72);
  const seqs = Array.from({ length: 2 }, () => toySequence(truth, 600, rng));
  const start = initCoupled(truth.chains);
  for (const ch of start.chains) for (const row of ch.W) for (const w of row) w[0] += 0.5 * rng.normal();
  const run = (lambdaW: number | number[][][][]) =>
    trainCoupled(start, seqs, { iterations: 4, lambdaU: 1, lambdaW, rng: new Rng(73), tol: 0 }).params;
  const maxMove = (p: CtplhmmParams, c: number, d: number) =>
    Math.max(
      ...p.chains[c].W.flatMap((row, i) => row.map((w, k) => Math.abs(w[d] - start.chains[c].W[i][k][d]))),
    );

  it('pins the entries with a huge ridge and frees the others', () => {
    // chain 0: every W entry pinned; chain 1: intercepts free, slopes pinned
    const lw = start.chains.map((ch, c) =>
      ch.W.map((row) => row.map((w) => w.map((_, d) => (c === 0 || d > 0 ? 1e9 : 1e-3)))),
    );
    const p = run(lw);
    for (let d = 0; d < start.chains[0].featureDim; d++) expect(maxMove(p, 0, d)).toBeLessThan(1e-6);
    expect(maxMove(p, 1, 1)).toBeLessThan(1e-3);
    expect(maxMove(p, 1, 0)).toBeGreaterThan(1e-2);
    // a scalar ridge of the same small value moves chain 0 too
    expect(maxMove(run(1e-3), 0, 0)).toBeGreaterThan(1e-2);
  });
});

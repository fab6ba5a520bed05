/**
 * The coupled approximations against exact product-space inference (algorithms.md 3.6 items 1 and 3):
 * particle-filter likelihood, Gibbs/FFBS posterior marginals and pairwise co-occurrences.
 */
import { describe, expect, it } from 'vitest';
import { Rng } from '../../../src/core/prng.ts';
import {
  coupledLogLikelihood,
  coupledLogLikelihoodAnnealed,
  coupledPosteriorMarginals,
  exactCoupledPosterior,
  independentLogLikelihood,
  initCoupled,
  sampleCoupledStates,
} from '../../../src/models/coupled-tplhmm.ts';
import type { TplhmmParams } from '../../../src/models/model-types.ts';
import { tplhmmLogLik } from './reference-tplhmm.ts';
import { toyCoupled, toySequence } from './toy-models.ts';

function mae(a: ArrayLike<number>, b: ArrayLike<number>): number {
  let s = 0;
  for (let i = 0; i < a.length; i++) s += Math.abs(a[i] - b[i]);
  return s / a.length;
}

describe.each([
  { C: 2, N: 3, T: 200, seed: 11 },
  { C: 3, N: 4, T: 120, seed: 12 },
])('coupled inference vs exact product space (C=$C, N=$N)', ({ C, N, T, seed }) => {
  const params = toyCoupled(C, N, 3, seed, 1.5, 0.7);
  const seq = toySequence(params, T, new Rng(seed + 100));
  const exact = exactCoupledPosterior(params, seq);

  it('particle filter LL is within 3 PF standard deviations of the exact LL', () => {
    const pf = coupledLogLikelihood(params, seq, { particles: 1500, rng: new Rng(seed + 1), runs: 5 });
    expect(Number.isFinite(exact.logLik)).toBe(true);
    expect(pf.sd).toBeGreaterThan(0);
    expect(pf.sd).toBeLessThan(1);
    expect(Math.abs(pf.mean - exact.logLik)).toBeLessThan(3 * pf.sd);
    // The coupled model explains its own data better than its chains taken independently.
    expect(exact.logLik).toBeGreaterThan(independentLogLikelihood(params, seq) + 5);
  });

  it('Gibbs marginals and co-occurrences match the exact posterior at K = 1000', () => {
    for (const raoBlackwell of [false, true]) {
      const g = coupledPosteriorMarginals(params, seq, {
        samples: 1000,
        burnIn: 50,
        rng: new Rng(seed + 2),
        raoBlackwell,
      });
      for (let c = 0; c < C; c++) {
        const err = mae(g.gamma[c], exact.gamma[c]);
        expect(err).toBeLessThan(raoBlackwell ? 0.012 : 0.02);
      }
      for (let c = 0; c < C; c++)
        for (let d = c + 1; d < C; d++) {
          // Time-summed joint occupancies, compared per frame.
          const a = exact.cooc[c][d]!.map((v) => v / T);
          const b = g.cooc[c][d]!.map((v) => v / T);
          expect(mae(a, b)).toBeLessThan(0.005);
        }
    }
  });

  it('Gibbs error shrinks with more samples (about 1/sqrt(K))', () => {
    const small = coupledPosteriorMarginals(params, seq, {
      samples: 40,
      burnIn: 50,
      rng: new Rng(seed + 3),
      raoBlackwell: false,
    });
    const big = coupledPosteriorMarginals(params, seq, {
      samples: 1000,
      burnIn: 50,
      rng: new Rng(seed + 3),
      raoBlackwell: false,
    });
    const eSmall = mae(small.gamma[0], exact.gamma[0]);
    const eBig = mae(big.gamma[0], exact.gamma[0]);
    expect(eBig).toBeLessThan(eSmall / 2.5);
  });
});

describe('annealed importance sampling from the independent TPLHMMs', () => {
  it('matches the exact LL within 3 run standard deviations (moderate coupling)', () => {
    for (const { C, N, seed } of [
      { C: 2, N: 3, seed: 14 },
      { C: 3, N: 4, seed: 15 },
    ]) {
      const params = toyCoupled(C, N, 3, seed, 0.7, 0.7);
      const seq = toySequence(params, 150, new Rng(seed + 100));
      const exact = exactCoupledPosterior(params, seq).logLik;
      const ais = coupledLogLikelihoodAnnealed(params, seq, { rng: new Rng(seed + 1), levels: 100, runs: 5 });
      expect(ais.independent).toBeCloseTo(independentLogLikelihood(params, seq), 9);
      expect(exact - ais.independent).toBeGreaterThan(3);
      expect(ais.sd).toBeLessThan(2);
      expect(Math.abs(ais.mean - exact)).toBeLessThan(3 * ais.sd + 0.05);
      expect(Math.abs(ais.pooled - exact)).toBeLessThan(3 * ais.sd + 0.05);
    }
  });

  it('stays exact where the particle filter degenerates (a rare move needed only frames later)', () => {
    // Chain 0: states 1 and 2 share one Gaussian; the data stay at that level for 120 frames, then return
    // to 0, which only state 1 can do (back move, probability 1e-6). Under the prior the path drifts 1 -> 2
    // (0.1 per frame), so after 120 frames almost no particle is left in state 1.
    const succ = [
      [0, 1],
      [1, 2, 0],
      [2, 3, 1],
      [3, 0, 2],
    ];
    const chain = (means: number[]): TplhmmParams => ({
      nStates: 4,
      succ,
      means,
      sds: [0.2, 0.2, 0.2, 0.2],
      pi: [0.97, 0.01, 0.01, 0.01],
      featureDim: 1,
      W: succ.map((row) => row.map((_, k) => [Math.log([0.9, 0.1, 1e-6][k])])),
    });
    const p = initCoupled([chain([0, 1, 1, 2]), chain([0, 1, 2, 3])]);
    const rng = new Rng(5);
    for (const [c, d] of [
      [0, 1],
      [1, 0],
    ])
      for (const row of p.U[c][d]) for (let j = 0; j < row.length; j++) row[j] = 0.3 * rng.normal();
    const T = 130;
    const y0 = Float64Array.from({ length: T }, (_, t) => (t < 5 || t >= 125 ? 0 : 1) + 0.2 * rng.normal());
    const s1 = sampleCoupledStates(p, null, T, new Rng(6));
    const seq = { obs: [y0, Float64Array.from(s1[1], (s) => s + 0.2 * rng.normal())], phi: null };
    const exact = exactCoupledPosterior(p, seq).logLik;
    const pf = coupledLogLikelihood(p, seq, { particles: 1000, rng: new Rng(7) });
    const ais = coupledLogLikelihoodAnnealed(p, seq, { rng: new Rng(8), levels: 50, runs: 5 });
    expect(pf.mean).toBeLessThan(exact - 5);
    expect(Math.abs(ais.mean - exact)).toBeLessThan(Math.max(3 * ais.sd, 0.1));
  });

  it('is exact at U = 0 (every weight is 1)', () => {
    const params = initCoupled(toyCoupled(2, 3, 3, 16, 0).chains);
    const seq = toySequence(params, 60, new Rng(17));
    const ais = coupledLogLikelihoodAnnealed(params, seq, { rng: new Rng(18), levels: 5, runs: 3 });
    for (const r of ais.runs) expect(r).toBeCloseTo(exactCoupledPosterior(params, seq).logLik, 9);
  });
});

describe('coupled model with U = 0 (algorithms.md 3.6 item 3)', () => {
  const params = initCoupled(toyCoupled(3, 4, 3, 21, 0).chains);
  const seq = toySequence(params, 150, new Rng(22));
  const reference = params.chains.reduce((s, ch, c) => s + tplhmmLogLik(ch, seq.obs[c], seq.phi), 0);

  it('exact product-space LL equals the sum of the stream TPLHMM LLs', () => {
    expect(exactCoupledPosterior(params, seq).logLik).toBeCloseTo(reference, 8);
    expect(independentLogLikelihood(params, seq)).toBeCloseTo(reference, 8);
  });

  it('particle filter LL equals the sum of stream LLs within PF error', () => {
    const pf = coupledLogLikelihood(params, seq, { particles: 1000, rng: new Rng(23) });
    expect(Math.abs(pf.mean - reference)).toBeLessThan(3 * pf.sd + 1e-9);
  });

  it('with uninformative emissions a single particle is exact, whatever U is', () => {
    const coupled = toyCoupled(3, 4, 3, 24, 2);
    for (const ch of coupled.chains) {
      ch.means.fill(0.5);
      ch.sds.fill(1.3);
    }
    const s = toySequence(coupled, 80, new Rng(25));
    const exact = exactCoupledPosterior(coupled, s).logLik;
    const one = coupledLogLikelihood(coupled, s, { particles: 1, rng: new Rng(26), runs: 3 });
    for (const r of one.runs) expect(r).toBeCloseTo(exact, 9);
  });
});

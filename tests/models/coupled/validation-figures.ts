/**
 * Prints the validation figures of the coupled model (algorithms.md 3.6) for reports:
 *   npx tsx tests/models/coupled/validation-figures.ts
 * The same set-ups as inference.test.ts and mcem.test.ts, with the numbers instead of pass/fail.
 */
import { Rng } from '../../../src/core/prng.ts';
import {
  coupledLogLikelihood,
  coupledLogLikelihoodAnnealed,
  coupledPosteriorMarginals,
  exactCoupledEM,
  exactCoupledPosterior,
  independentLogLikelihood,
  initCoupled,
  trainCoupled,
} from '../../../src/models/coupled-tplhmm.ts';
import type { CtplhmmParams } from '../../../src/models/model-types.ts';
import { centredU, corr, norm, toyCoupled, toySequence } from './toy-models.ts';

function mae(a: ArrayLike<number>, b: ArrayLike<number>): number {
  let s = 0;
  for (let i = 0; i < a.length; i++) s += Math.abs(a[i] - b[i]);
  return s / a.length;
}

for (const { C, N, T, seed } of [
  { C: 2, N: 3, T: 200, seed: 11 },
  { C: 3, N: 4, T: 120, seed: 12 },
]) {
  const params = toyCoupled(C, N, 3, seed, 1.5, 0.7);
  const seq = toySequence(params, T, new Rng(seed + 100));
  const exact = exactCoupledPosterior(params, seq);
  const pf = coupledLogLikelihood(params, seq, { particles: 1500, rng: new Rng(seed + 1), runs: 5 });
  console.log(
    `C=${C} N=${N} T=${T}: exact LL ${exact.logLik.toFixed(3)}, PF(1500 x 5) ${pf.mean.toFixed(3)} sd ${pf.sd.toFixed(3)}` +
      ` (|diff|/sd ${(Math.abs(pf.mean - exact.logLik) / pf.sd).toFixed(2)}), independent LL ${independentLogLikelihood(params, seq).toFixed(3)}`,
  );
  const ais = coupledLogLikelihoodAnnealed(params, seq, { rng: new Rng(seed + 4), levels: 200, runs: 5 });
  console.log(
    `  AIS (200 levels x 5 runs): mean ${ais.mean.toFixed(3)} sd ${ais.sd.toFixed(3)} pooled ${ais.pooled.toFixed(3)}`,
  );
  for (const raoBlackwell of [false, true]) {
    for (const K of [100, 1000]) {
      const g = coupledPosteriorMarginals(params, seq, {
        samples: K,
        burnIn: 50,
        rng: new Rng(seed + 2),
        raoBlackwell,
      });
      const m = g.gamma.map((x, c) => mae(x, exact.gamma[c]).toFixed(4)).join(' ');
      const co = mae(
        exact.cooc[0][1]!.map((v) => v / T),
        g.cooc[0][1]!.map((v) => v / T),
      ).toFixed(5);
      console.log(
        `  Gibbs K=${K}${raoBlackwell ? ' (Rao-Blackwellised)' : ''}: marginal MAE per chain ${m}; co-occurrence MAE ${co}`,
      );
    }
  }
}

const truth = toyCoupled(2, 3, 2, 61, 2, 0.5);
const rng = new Rng(62);
const seqs = Array.from({ length: 3 }, () => toySequence(truth, 1000, rng));
const ll = (p: CtplhmmParams) => seqs.reduce((s, q) => s + exactCoupledPosterior(p, q).logLik, 0);
const start = initCoupled(truth.chains);
for (const ch of start.chains) for (const row of ch.W) for (const w of row) w[0] += 0.5 * rng.normal();
const tplhmm = exactCoupledEM(start, seqs, { iterations: 8, fixU: true }).params;
const trace: number[] = [];
const mc = trainCoupled(tplhmm, seqs, {
  iterations: 10,
  lambdaU: 1,
  rng: new Rng(63),
  tol: 0,
  onIteration: (_i, cur) => {
    trace.push(ll(cur()));
    return undefined;
  },
});
const ex = exactCoupledEM(tplhmm, seqs, { iterations: 20, lambdaU: 1 });
console.log(
  `MCEM vs exact EM (C=2, N=3, T=3000, strong U): truth LL ${ll(truth).toFixed(2)}, independent TPLHMMs ${ll(tplhmm).toFixed(2)}`,
);
console.log(`  exact LL at the MCEM parameters per iteration: ${trace.map((v) => v.toFixed(1)).join(' ')}`);
console.log(
  `  final: MCEM ${ll(mc.params).toFixed(2)}, exact EM ${ll(ex.params).toFixed(2)} (relative gap ${(Math.abs(ll(mc.params) - ll(ex.params)) / Math.abs(ll(ex.params))).toExponential(2)})`,
);
for (const [c, d] of [
  [0, 1],
  [1, 0],
]) {
  const t = centredU(truth, c, d);
  const m = centredU(mc.params, c, d);
  const e = centredU(ex.params, c, d);
  console.log(
    `  U[${c}][${d}] (double-centred): corr(MCEM, truth) ${corr(m, t).toFixed(3)}, corr(MCEM, exact EM) ${corr(m, e).toFixed(3)}, ` +
      `|MCEM|/|truth| ${(norm(m) / norm(t)).toFixed(3)}, |exact|/|truth| ${(norm(e) / norm(t)).toFixed(3)}`,
  );
}

// Optional: MCEM at the realistic size (C = 6, N = 10, 4000 frames): `... validation-figures.ts --large`.
if (process.argv.includes('--large')) {
  const big = toyCoupled(6, 10, 6, 71, 0.5, 0.5);
  const r = new Rng(72);
  const train = Array.from({ length: 40 }, () => toySequence(big, 100, r));
  const heldOut = Array.from({ length: 10 }, () => toySequence(big, 100, r));
  const fit = trainCoupled(initCoupled(big.chains), train, {
    rng: new Rng(73),
    iterations: 10,
    samples: 20,
    tol: 0,
  });
  let num = 0;
  let da = 0;
  let db = 0;
  for (let c = 0; c < 6; c++)
    for (let d = 0; d < 6; d++) {
      if (c === d) continue;
      const a = centredU(big, c, d);
      const b = centredU(fit.params, c, d);
      for (let q = 0; q < a.length; q++) {
        num += a[q] * b[q];
        da += a[q] ** 2;
        db += b[q] ** 2;
      }
    }
  const gain = (p: CtplhmmParams) => {
    let g = 0;
    let v = 0;
    for (const [k, s] of heldOut.entries()) {
      const e = coupledLogLikelihoodAnnealed(p, s, { rng: new Rng(k), levels: 30, runs: 3 });
      g += e.pooled - e.independent;
      v += e.sd ** 2 / 3;
    }
    return `${g.toFixed(1)} (sd ${Math.sqrt(v).toFixed(1)})`;
  };
  console.log(
    `C=6 N=10, 4000 frames: corr(U learned, U true) ${(num / Math.sqrt(da * db)).toFixed(3)}, norm ratio ${Math.sqrt(db / da).toFixed(3)}; ` +
      `held-out AIS gain over the same chains with U = 0: learned ${gain(fit.params)}, truth ${gain(big)}`,
  );
}

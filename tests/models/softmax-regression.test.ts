import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import {
  fitSoftmaxNewton,
  type RidgePrior,
  type SoftmaxData,
  softmaxObjective,
} from '../../src/models/softmax-regression.ts';

function randomProblem(rng: Rng, K: number, D: number, M: number): { data: SoftmaxData; prior: RidgePrior } {
  const features = new Float64Array(M * D);
  const targets = new Float64Array(M * K);
  const weights = new Float64Array(M);
  for (let m = 0; m < M; m++) {
    features[m * D] = 1;
    for (let d = 1; d < D; d++) features[m * D + d] = rng.normal();
    let s = 0;
    for (let j = 0; j < K; j++) s += targets[m * K + j] = rng.next() ** 3;
    for (let j = 0; j < K; j++) targets[m * K + j] /= s;
    weights[m] = rng.next();
  }
  const center = Float64Array.from({ length: K * D }, () => rng.normal());
  const lambda = Float64Array.from({ length: K * D }, () => 0.1 + rng.next());
  return {
    data: { nClasses: K, dim: D, nExamples: M, features, targets, weights },
    prior: { center, lambda },
  };
}

describe('softmax regression', () => {
  it('has an analytic gradient and Hessian matching central finite differences', () => {
    const rng = new Rng(1);
    const { data, prior } = randomProblem(rng, 3, 4, 50);
    const P = 12;
    const W = Float64Array.from({ length: P }, () => rng.normal());
    const ev = softmaxObjective(data, prior, W, true);
    const h = 1e-5;
    for (let a = 0; a < P; a++) {
      const wp = Float64Array.from(W);
      const wm = Float64Array.from(W);
      wp[a] += h;
      wm[a] -= h;
      const ep = softmaxObjective(data, prior, wp, false);
      const em = softmaxObjective(data, prior, wm, false);
      const fd = (ep.value - em.value) / (2 * h);
      expect(Math.abs(fd - ev.grad[a]) / (1 + Math.abs(ev.grad[a]))).toBeLessThan(1e-6);
      for (let b = 0; b < P; b++) {
        const fdh = (ep.grad[b] - em.grad[b]) / (2 * h);
        expect(Math.abs(fdh - ev.hess![a * P + b]) / (1 + Math.abs(ev.hess![a * P + b]))).toBeLessThan(1e-6);
      }
    }
  });

  it('Newton with backtracking increases Q monotonically and reaches a stationary point', () => {
    const rng = new Rng(2);
    const { data, prior } = randomProblem(rng, 4, 3, 300);
    let W: Float64Array = new Float64Array(12);
    let last = softmaxObjective(data, prior, W).value;
    for (let it = 0; it < 10; it++) {
      const r = fitSoftmaxNewton(data, prior, W, { maxIter: 1 });
      expect(r.value).toBeGreaterThanOrEqual(last - 1e-12 * Math.abs(last));
      last = r.value;
      W = r.W;
    }
    const final = fitSoftmaxNewton(data, prior, W, { maxIter: 20, gradTol: 1e-10 });
    expect(final.gradNorm).toBeLessThan(1e-7);
  });

  it('recovers known logistic weights from sampled hard labels', () => {
    const rng = new Rng(3);
    const K = 3;
    const D = 3;
    const M = 100_000;
    const truth = [0, 0, 0, 1, 2, -1, -0.5, -1, 1.5];
    const features = new Float64Array(M * D);
    const targets = new Float64Array(M * K);
    const weights = new Float64Array(M).fill(1);
    for (let m = 0; m < M; m++) {
      features[m * D] = 1;
      features[m * D + 1] = rng.normal();
      features[m * D + 2] = rng.normal();
      const logits = [0, 1, 2].map(
        (j) => truth[j * D] + truth[j * D + 1] * features[m * D + 1] + truth[j * D + 2] * features[m * D + 2],
      );
      const mx = Math.max(...logits);
      const p = logits.map((l) => Math.exp(l - mx));
      targets[m * K + rng.categorical(p)] = 1;
    }
    const prior = { center: new Float64Array(9), lambda: new Float64Array(9).fill(1e-3) };
    const r = fitSoftmaxNewton(
      { nClasses: K, dim: D, nExamples: M, features, targets, weights },
      prior,
      new Float64Array(9),
      {
        maxIter: 30,
      },
    );
    // Identifiable up to a common shift of all rows: compare differences to class 0.
    for (let j = 1; j < K; j++)
      for (let d = 0; d < D; d++) {
        const est = r.W[j * D + d] - r.W[d];
        expect(Math.abs(est - truth[j * D + d])).toBeLessThan(0.06);
      }
  });
});

import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import { sineTemplate } from '../../src/models/emission-templates.ts';
import { compileTopology, samplePath } from '../../src/models/forward-backward.ts';
import {
  durationPrior,
  lhmmFromTemplate,
  lhmmLogLik,
  priorLogDensity,
  trainLhmm,
} from '../../src/models/loop-hmm.ts';
import { loopSuccessors } from '../../src/models/loop-topology.ts';
import type { LhmmParams, TplhmmParams } from '../../src/models/model-types.ts';
import { type ContextSequence, tplhmmFromLhmm, tplhmmTransitions } from '../../src/models/tp-loop-hmm.ts';
import { shakeCrossings } from '../../src/models/training-data.ts';
import {
  chooseDurationStrength,
  chooseRidge,
  lhmmSequenceLogLiks,
  oneStandardErrorRule,
  shakeCycleFrames,
  validationFolds,
} from '../../src/models/validation.ts';
import { sampleLhmm } from './helpers.ts';

/** Distinct emissions per state so that the dwell times are identifiable. */
const RAMP = { name: 'ramp6', nStates: 6, nIntervals: 6, assign: [0, 1, 2, 3, 4, 5] };

function rampChain(dwell: number): LhmmParams {
  const p = lhmmFromTemplate(RAMP, -10, 10);
  p.A = p.succ.map((row) => (row.length === 2 ? [1 - 1 / dwell, 1 / dwell] : [1 - 1 / dwell, 1 / dwell, 0]));
  return p;
}

/** Mean dwell (frames) of a fitted chain: 1 / (1 - a_self) averaged over states. */
function meanDwell(p: LhmmParams): number {
  return p.A.reduce((a, row) => a + 1 / (1 - row[0]), 0) / p.nStates;
}

describe('MAP duration prior (loop-hmm.ts)', () => {
  const rng = new Rng(11);
  const truth = rampChain(4);
  const seqs = Array.from({ length: 30 }, () => sampleLhmm(truth, 60, rng));
  const init = lhmmFromTemplate(RAMP, -10, 10);
  const succ = loopSuccessors(6);

  it('durationPrior has the requested mean dwell and strength', () => {
    const prior = durationPrior(succ, new Array(6).fill(8), 50);
    for (const row of prior) {
      expect(row.reduce((a, b) => a + b, 0)).toBeCloseTo(50, 12);
      expect(row[0] / (row[0] + row[1])).toBeCloseTo(1 - 1 / 8, 12);
      if (row.length === 3) expect(row[2]).toBe(0);
    }
  });

  it('never decreases LL + log prior, and pulls the dwell toward the prior as the strength grows', () => {
    const ml = trainLhmm(init, seqs, { maxIter: 200, tol: 1e-10, maxBack: 1, minNext: 0 });
    expect(meanDwell(ml.params)).toBeGreaterThan(3);
    expect(meanDwell(ml.params)).toBeLessThan(5);
    let last = meanDwell(ml.params);
    for (const strength of [30, 300, 3000]) {
      const prior = durationPrior(succ, new Array(6).fill(16), strength);
      const fit = trainLhmm(init, seqs, { maxIter: 200, tol: 1e-10, maxBack: 1, minNext: 0, prior });
      const h = fit.objectiveHistory;
      for (let k = 1; k < h.length; k++)
        expect(h[k]).toBeGreaterThanOrEqual(h[k - 1] - 1e-9 * Math.abs(h[k - 1]));
      // objective = exact LL + log prior of the returned parameters
      const obj = lhmmLogLik(fit.params, seqs) + priorLogDensity(prior, fit.params.A);
      expect(Math.abs(obj - h[h.length - 1]) / Math.abs(obj)).toBeLessThan(1e-9);
      const d = meanDwell(fit.params);
      expect(d).toBeGreaterThan(last);
      expect(d).toBeLessThan(16);
      last = d;
    }
    expect(last).toBeGreaterThan(12);
  });

  it('chooseDurationStrength keeps the data where they disagree with the prior, the prior where they cannot tell', () => {
    const segs = seqs.map((_, r) => ({ subject: r % 2 ? 's1' : 's2', episode: `e${r}` }));
    const folds = validationFolds(segs)!;
    // Long sequences of a dwell-4 chain: a dwell-16 prior contradicts them, so validation rejects it.
    const wrong = chooseDurationStrength(seqs, folds, RAMP, 6 * 16, {
      strengths: [0, 100, 3000],
      maxIter: 60,
    });
    expect(wrong.chosen).toBeLessThan(3000);
    // A prior at the truth costs nothing: the rule then takes the most regularised candidate.
    const right = chooseDurationStrength(seqs, folds, RAMP, 6 * 4, {
      strengths: [0, 100, 3000],
      maxIter: 60,
    });
    expect(right.chosen).toBe(3000);
  });
});

describe('one-standard-error rule', () => {
  it('takes the most regularised candidate within one SE of the best, else the best', () => {
    // candidate 0 (most regularised) is worse by 1 nat in total with a large per-segment spread -> within 1 SE
    const best = Float64Array.from([-10, -12, -8, -11]);
    const close = Float64Array.from([-10.9, -11.5, -8.6, -11.0]);
    expect(oneStandardErrorRule([close, best]).index).toBe(0);
    // consistently 1 nat worse on every segment: SE of the paired difference is 0 -> rejected
    const worse = best.map((v) => v - 1);
    expect(oneStandardErrorRule([worse, best]).index).toBe(1);
  });
});

describe('validation folds and shake cycle', () => {
  it('leaves one subject out, else splits episodes odd/even', () => {
    expect(
      Array.from(
        validationFolds([
          { subject: 'b', episode: 'x' },
          { subject: 'a', episode: 'y' },
        ])!.fold,
      ),
    ).toEqual([1, 0]);
    const one = validationFolds([
      { subject: 's', episode: 'e1' },
      { subject: 's', episode: 'e2' },
      { subject: 's', episode: 'e3' },
    ])!;
    expect(Array.from(one.fold)).toEqual([0, 1, 0]);
    expect(validationFolds([{ subject: 's', episode: 'e' }])).toBeNull();
  });

  it('counts two dead-band crossings per cycle of a noisy sine, none for noise alone', () => {
    const rng = new Rng(3);
    const f = 2.5;
    const x = Float64Array.from(
      { length: 1250 },
      (_, t) => Math.sin((2 * Math.PI * f * t) / 125) + rng.normal(0, 0.04),
    );
    expect(Math.abs(shakeCrossings(x).length - 2 * f * 10)).toBeLessThanOrEqual(1);
    const noise = Float64Array.from({ length: 1250 }, () => rng.normal(0, 0.04));
    expect(shakeCrossings(noise).length).toBeLessThan(10);
    // split into short segments, the episode-level crossings still give the cycle
    const segs = Array.from({ length: 50 }, (_, k) => {
      const cr = shakeCrossings(x).filter((t) => t >= k * 25 && t < (k + 1) * 25).length;
      return { motion: [x.subarray(k * 25, (k + 1) * 25)], crossings: [cr] };
    });
    expect(Math.abs(shakeCycleFrames(segs, 0)! / (125 / f) - 1)).toBeLessThan(0.03);
  });
});

describe('validated TPLHMM ridge', () => {
  const D = 2;
  const base = lhmmFromTemplate(sineTemplate(8, 7), -10, 10);

  function sample(p: TplhmmParams, n: number, T: number, rng: Rng, seed: number): ContextSequence[] {
    const topo = compileTopology(p.succ);
    return Array.from({ length: n }, () => {
      const phi = new Float64Array(T * D);
      let z = rng.normal();
      for (let t = 0; t < T; t++) {
        z = 0.97 * z + Math.sqrt(1 - 0.97 ** 2) * rng.normal();
        phi[t * D] = 1;
        phi[t * D + 1] = z;
      }
      const path = samplePath(topo, p.pi, T, tplhmmTransitions(p, topo, phi, T), topo.nnz, rng.fork(seed));
      return { y: Float64Array.from(path, (s) => rng.normal(p.means[s], p.sds[s])), phi };
    });
  }

  function run(slope: number) {
    const truth = tplhmmFromLhmm(base, D);
    truth.W = truth.succ.map((row) =>
      row.map((_, k) => (k === 0 ? [0.5, slope] : k === 1 ? [0, 0] : [-2.5, 0])),
    );
    const rng = new Rng(21);
    const seqs = sample(truth, 16, 300, rng, 1);
    const lhmm = trainLhmm(
      base,
      seqs.map((s) => s.y),
      { maxIter: 60, tol: 1e-8 },
    ).params;
    const folds = validationFolds(seqs.map((_, r) => ({ subject: r % 2 ? 's1' : 's2', episode: `e${r}` })))!;
    return chooseRidge(lhmm, seqs, folds, D, { lambdas: [1e4, 10, 0.1], maxIter: 8, newtonIter: 3 });
  }

  it('picks a small ridge when transitions depend on the feature', () => {
    const r = run(2);
    expect(r.chosen).toBeLessThan(1e4);
    expect(r.candidates.find((c) => c.value === r.chosen)!.logLik).toBeGreaterThan(r.candidates[0].logLik);
  });

  it('picks the large-ridge end (the LHMM) when the feature is noise', () => {
    expect(run(0).chosen).toBe(1e4);
  });

  it('per-sequence LHMM likelihoods sum to lhmmLogLik', () => {
    const rng = new Rng(5);
    const ys = Array.from({ length: 4 }, () => sampleLhmm(base, 50, rng));
    const per = lhmmSequenceLogLiks(base, ys);
    expect(per.reduce((a, b) => a + b, 0)).toBeCloseTo(lhmmLogLik(base, ys), 8);
  });
});

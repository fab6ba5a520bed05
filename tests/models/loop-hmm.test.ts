import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import { DEFAULT_TEMPLATES, sineTemplate } from '../../src/models/emission-templates.ts';
import { fitStreamLhmm, lhmmFromTemplate, lhmmLogLik, trainLhmm } from '../../src/models/loop-hmm.ts';
import type { LhmmParams } from '../../src/models/model-types.ts';
import { sampleLhmm } from './helpers.ts';

/** Distinct emissions per state (a ramp that loops back) so that every a_ij is identifiable. */
const RAMP = { name: 'ramp6', nStates: 6, nIntervals: 6, assign: [0, 1, 2, 3, 4, 5] };
function truthModel(): LhmmParams {
  const p = lhmmFromTemplate(RAMP, -10, 10);
  p.A = p.succ.map((row, i) =>
    row.length === 2 ? [0.7, 0.3] : [0.55 + 0.05 * (i % 3), 0.4 - 0.05 * (i % 3), 0.05],
  );
  p.pi = [0.5, 0.1, 0.1, 0.1, 0.1, 0.1];
  return p;
}

describe('Loop HMM', () => {
  it('templates trace one shake: mid, up, mid, down, within the interval range', () => {
    for (const t of DEFAULT_TEMPLATES) {
      expect(t.assign.length).toBe(t.nStates);
      const mid = (t.nIntervals - 1) / 2;
      expect(Math.abs(t.assign[0] - mid)).toBeLessThanOrEqual(0.5);
      const up = t.assign.indexOf(Math.max(...t.assign));
      const down = t.assign.indexOf(Math.min(...t.assign));
      expect(up).toBeLessThan(down);
      for (const a of t.assign) expect(a >= 0 && a < t.nIntervals).toBe(true);
    }
    expect(DEFAULT_TEMPLATES[0].assign).toEqual([1, 2, 1, 0]);
  });

  it('Baum-Welch never lowers the likelihood, keeps rows stochastic and topology zeros zero, recovers a_ij', () => {
    const truth = truthModel();
    const rng = new Rng(1);
    const seqs = Array.from({ length: 20 }, () => sampleLhmm(truth, 500, rng));
    const init = lhmmFromTemplate(RAMP, -10, 10);
    const fit = trainLhmm(init, seqs, { maxIter: 300, tol: 1e-10 });
    for (let k = 1; k < fit.history.length; k++)
      expect(fit.history[k]).toBeGreaterThanOrEqual(fit.history[k - 1] - 1e-9 * Math.abs(fit.history[k - 1]));
    expect(fit.history.length).toBeGreaterThan(5);
    // Dense view: every entry outside succ(i) is exactly 0 and every row sums to 1.
    for (let i = 0; i < 6; i++) {
      const dense = new Array<number>(6).fill(0);
      fit.params.succ[i].forEach((j, k) => {
        dense[j] = fit.params.A[i][k];
      });
      for (let j = 0; j < 6; j++) if (!fit.params.succ[i].includes(j)) expect(dense[j]).toBe(0);
      expect(Math.abs(dense.reduce((a, b) => a + b, 0) - 1)).toBeLessThan(1e-12);
      for (let k = 0; k < truth.A[i].length; k++)
        expect(Math.abs(fit.params.A[i][k] - truth.A[i][k])).toBeLessThan(0.04);
    }
    expect(Math.abs(lhmmLogLik(fit.params, seqs) - fit.logLik) / Math.abs(fit.logLik)).toBeLessThan(1e-12);
  });

  it('picks a shake template that explains a sampled shake better than the others', () => {
    const truth = lhmmFromTemplate(sineTemplate(8, 7), -10, 10);
    truth.A = truth.succ.map((row) => (row.length === 2 ? [0.5, 0.5] : [0.5, 0.45, 0.05]));
    const rng = new Rng(2);
    const seqs = Array.from({ length: 10 }, () => sampleLhmm(truth, 400, rng));
    const fit = fitStreamLhmm(seqs);
    expect(fit.candidates.length).toBe(DEFAULT_TEMPLATES.length);
    const best = fit.candidates.reduce((a, b) => (b.score > a.score ? b : a));
    expect(fit.template).toBe(best.template);
    expect(fit.template).toBe('sine8x7');
  });
});

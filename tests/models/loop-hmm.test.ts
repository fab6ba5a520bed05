import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import { DEFAULT_TEMPLATES, sineTemplate } from '../../src/models/emission-templates.ts';
import {
  boxedMultinomial,
  fitStreamLhmm,
  lhmmFromTemplate,
  lhmmLogLik,
  trainLhmm,
} from '../../src/models/loop-hmm.ts';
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

describe('loop bounds in the M-step', () => {
  it('boxedMultinomial is the exact constrained maximiser (grid search check)', () => {
    const rng = new Rng(8);
    for (let trial = 0; trial < 30; trial++) {
      const c = [rng.next() * 100, rng.next() * 10, rng.next() * 30];
      const lo = [1e-6, 0.05, 1e-6];
      const hi = [1, 1, 0.05];
      const p = boxedMultinomial(c, lo, hi);
      expect(Math.abs(p[0] + p[1] + p[2] - 1)).toBeLessThan(1e-12);
      for (let k = 0; k < 3; k++) {
        expect(p[k]).toBeGreaterThanOrEqual(lo[k] - 1e-15);
        expect(p[k]).toBeLessThanOrEqual(hi[k] + 1e-15);
      }
      const f = (q: number[]) => c.reduce((a, ck, k) => a + ck * Math.log(q[k]), 0);
      let best = Number.NEGATIVE_INFINITY;
      for (let x = 0.05; x <= 1; x += 0.001)
        for (let z = 1e-6; z <= 0.05; z += 0.0005) {
          const y = 1 - x - z;
          if (y < 0.05) continue;
          best = Math.max(best, f([y, x, z]));
        }
      expect(f(Array.from(p))).toBeGreaterThanOrEqual(best - 1e-6 * Math.abs(best));
    }
  });

  it('keeps Baum-Welch monotone with active bounds and respects them', () => {
    const truth = lhmmFromTemplate(sineTemplate(8, 5), -5, 5);
    truth.A = truth.succ.map((r) => (r.length === 2 ? [0.97, 0.03] : [0.7, 0.02, 0.28])); // violates both bounds
    const rng = new Rng(9);
    const seqs = Array.from({ length: 10 }, () => sampleLhmm(truth, 300, rng));
    const fit = trainLhmm(lhmmFromTemplate(sineTemplate(8, 5), -5, 5), seqs, { maxIter: 50 });
    for (let k = 1; k < fit.history.length; k++)
      expect(fit.history[k]).toBeGreaterThanOrEqual(fit.history[k - 1] - 1e-9 * Math.abs(fit.history[k - 1]));
    for (const row of fit.params.A) {
      expect(row[1]).toBeGreaterThanOrEqual(0.05 - 1e-12);
      if (row.length === 3) expect(row[2]).toBeLessThanOrEqual(0.05 + 1e-12);
    }
  });
});

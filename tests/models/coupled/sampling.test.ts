/**
 * Ancestral sampling for synthesis (algorithms.md 3.3): transition frequencies match the model's
 * conditionals (chi-square goodness of fit), topology zeros are never taken, a seed gives one path, and
 * coupling raises the cross-stream co-occurrence statistics (5.1, 5.3; the paper's evaluation logic).
 */
import { describe, expect, it } from 'vitest';
import { Rng } from '../../../src/core/prng.ts';
import {
  chiSquareIndependence,
  chiSquareSf,
  contingency,
  normalizedMi,
} from '../../../src/evaluation/stats/chi-square.ts';
import {
  compileCoupledModel,
  coupledTransitionProbabilities,
  initCoupled,
  sampleCoupledStates,
} from '../../../src/models/coupled-tplhmm.ts';
import { toyCoupled, toyFeatures } from './toy-models.ts';

describe('sampleCoupledStates', () => {
  const params = toyCoupled(3, 3, 3, 51, 1.2);

  it('empirical transition frequencies match the conditional probabilities (chi-square)', () => {
    const T = 60000;
    const states = sampleCoupledStates(params, null, T, new Rng(52));
    const C = 3;
    const N = 3;
    // Counts per (chain, previous joint state, successor position).
    const counts = new Map<string, number[]>();
    let outside = 0;
    for (let t = 1; t < T; t++) {
      const prev = states.map((s) => s[t - 1]);
      for (let c = 0; c < C; c++) {
        const key = `${c}:${prev.join(',')}`;
        const row = params.chains[c].succ[prev[c]];
        const k = row.indexOf(states[c][t]);
        if (k < 0) outside++;
        let cnt = counts.get(key);
        if (!cnt) counts.set(key, (cnt = new Array(row.length).fill(0)));
        cnt[k]++;
      }
    }
    expect(outside).toBe(0);
    let x2 = 0;
    let df = 0;
    for (const [key, cnt] of counts) {
      const [c, rest] = key.split(':');
      const prev = rest.split(',').map(Number);
      const p = coupledTransitionProbabilities(params, Number(c), prev, null);
      const n = cnt.reduce((a, b) => a + b, 0);
      if (n < 50) continue;
      for (let k = 0; k < cnt.length; k++) x2 += (cnt[k] - n * p[k]) ** 2 / (n * p[k]);
      df += cnt.length - 1;
    }
    expect(df).toBeGreaterThan(C * N ** C);
    expect(chiSquareSf(x2, df)).toBeGreaterThan(0.001);
  });

  it('a wrong model is rejected by the same chi-square (the test has power)', () => {
    const T = 60000;
    const states = sampleCoupledStates(params, null, T, new Rng(53));
    const independent = initCoupled(params.chains);
    let x2 = 0;
    let df = 0;
    const counts = new Map<string, number[]>();
    for (let t = 1; t < T; t++) {
      const key = `0:${states.map((s) => s[t - 1]).join(',')}`;
      const row = params.chains[0].succ[states[0][t - 1]];
      let cnt = counts.get(key);
      if (!cnt) counts.set(key, (cnt = new Array(row.length).fill(0)));
      cnt[row.indexOf(states[0][t])]++;
    }
    for (const [key, cnt] of counts) {
      const prev = key.split(':')[1].split(',').map(Number);
      const p = coupledTransitionProbabilities(independent, 0, prev, null);
      const n = cnt.reduce((a, b) => a + b, 0);
      for (let k = 0; k < cnt.length; k++) x2 += (cnt[k] - n * p[k]) ** 2 / (n * p[k]);
      df += cnt.length - 1;
    }
    expect(chiSquareSf(x2, df)).toBeLessThan(1e-6);
  });

  it('with features: every move stays in the topology; same seed, same path', () => {
    const T = 5000;
    const phi = toyFeatures(T, 3, new Rng(54));
    const a = sampleCoupledStates(params, phi, T, new Rng(55));
    const b = sampleCoupledStates(compileCoupledModel(params), phi, T, new Rng(55));
    const c = sampleCoupledStates(params, phi, T, new Rng(56));
    expect(a).toEqual(b);
    expect(a).not.toEqual(c);
    let outside = 0;
    for (let ch = 0; ch < 3; ch++)
      for (let t = 1; t < T; t++) if (!params.chains[ch].succ[a[ch][t - 1]].includes(a[ch][t])) outside++;
    expect(outside).toBe(0);
  });

  it('initStates fixes frame 0 and bad initial states are rejected', () => {
    const init = Int32Array.from([2, 0, 1]);
    const s = sampleCoupledStates(params, null, 10, new Rng(57), init);
    expect(s.map((x) => x[0])).toEqual([2, 0, 1]);
    expect(() => sampleCoupledStates(params, null, 10, new Rng(57), Int32Array.from([3, 0, 0]))).toThrow(
      /initStates/,
    );
  });

  it('coupling raises the chi-square and NMI between streams compared with U = 0', () => {
    const coupled = toyCoupled(2, 4, 3, 58, 2);
    const independent = initCoupled(coupled.chains);
    const T = 20000;
    const phi = toyFeatures(T, 3, new Rng(59));
    const stat = (p: typeof coupled) => {
      const s = sampleCoupledStates(p, phi, T, new Rng(60));
      // Thinned to every 10th frame against autocorrelation (algorithms.md 5.1).
      const x = s[0].filter((_, t) => t % 10 === 0);
      const y = s[1].filter((_, t) => t % 10 === 0);
      const table = contingency(x, y, 4, 4);
      return { v: chiSquareIndependence(table).cramersV, nmi: normalizedMi(table) };
    };
    const sc = stat(coupled);
    const si = stat(independent);
    expect(sc.v).toBeGreaterThan(2 * si.v);
    expect(sc.nmi).toBeGreaterThan(3 * si.nmi);
  });
});

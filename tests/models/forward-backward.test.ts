import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import {
  compileTopology,
  ffbs,
  forwardBackward,
  samplePath,
  type Topology,
  viterbi,
} from '../../src/models/forward-backward.ts';
import { loopSuccessors } from '../../src/models/loop-topology.ts';

/** A random time-varying model on a sparse topology: rows of each A_t normalised over succ(i). */
function randomModel(topo: Topology, T: number, rng: Rng, varying: boolean) {
  const N = topo.nStates;
  const rowsPerT = varying ? T : 1;
  const trans = new Float64Array(rowsPerT * topo.nnz);
  for (let t = 0; t < rowsPerT; t++) {
    for (let i = 0; i < N; i++) {
      let s = 0;
      for (let e = topo.rowStart[i]; e < topo.rowStart[i + 1]; e++)
        s += trans[t * topo.nnz + e] = 0.1 + rng.next();
      for (let e = topo.rowStart[i]; e < topo.rowStart[i + 1]; e++) trans[t * topo.nnz + e] /= s;
    }
  }
  const pi = Array.from({ length: N }, () => 0.1 + rng.next());
  const ps = pi.reduce((a, b) => a + b, 0);
  for (let j = 0; j < N; j++) pi[j] /= ps;
  const logEmis = Float64Array.from({ length: T * N }, () => -40 * rng.next());
  return { trans, stride: varying ? topo.nnz : 0, pi, logEmis };
}

/** Exact log p(y), gamma and summed xi by enumerating every path (N^T). */
function bruteForce(topo: Topology, m: ReturnType<typeof randomModel>, T: number) {
  const N = topo.nStates;
  const edge = (i: number, j: number) => {
    const k = topo.succ[i].indexOf(j);
    return k < 0 ? -1 : topo.rowStart[i] + k;
  };
  const paths: { s: number[]; logp: number }[] = [];
  const s = new Array<number>(T).fill(0);
  const total = N ** T;
  for (let code = 0; code < total; code++) {
    let c = code;
    for (let t = 0; t < T; t++) {
      s[t] = c % N;
      c = Math.floor(c / N);
    }
    let logp = Math.log(m.pi[s[0]]) + m.logEmis[s[0]];
    let ok = true;
    for (let t = 1; t < T && ok; t++) {
      const e = edge(s[t - 1], s[t]);
      if (e < 0) ok = false;
      else logp += Math.log(m.trans[t * m.stride + e]) + m.logEmis[t * N + s[t]];
    }
    if (ok) paths.push({ s: s.slice(), logp });
  }
  const mx = Math.max(...paths.map((p) => p.logp));
  const z = paths.reduce((a, p) => a + Math.exp(p.logp - mx), 0);
  const logLik = mx + Math.log(z);
  const gamma = new Float64Array(T * N);
  const xi = new Float64Array(topo.nnz);
  for (const p of paths) {
    const w = Math.exp(p.logp - logLik);
    for (let t = 0; t < T; t++) gamma[t * N + p.s[t]] += w;
    for (let t = 1; t < T; t++) xi[edge(p.s[t - 1], p.s[t])] += w;
  }
  const best = paths.reduce((a, b) => (b.logp > a.logp ? b : a));
  return { logLik, gamma, xi, best };
}

describe('forward-backward', () => {
  for (const varying of [false, true]) {
    it(`matches brute-force enumeration on a 3-state loop, T = 6 (${varying ? 'time-varying' : 'constant'})`, () => {
      const topo = compileTopology(loopSuccessors(3));
      const T = 6;
      const m = randomModel(topo, T, new Rng(varying ? 2 : 1), varying);
      const ref = bruteForce(topo, m, T);
      const xiSum = new Float64Array(topo.nnz);
      const xiFrames = new Float64Array(T * topo.nnz);
      const fb = forwardBackward(topo, m.pi, m.logEmis, T, m.trans, m.stride, { xiSum, xiFrames });
      expect(Math.abs(fb.logLik - ref.logLik) / Math.abs(ref.logLik)).toBeLessThan(1e-12);
      for (let a = 0; a < ref.gamma.length; a++)
        expect(Math.abs(fb.gamma[a] - ref.gamma[a])).toBeLessThan(1e-12);
      for (let e = 0; e < topo.nnz; e++) expect(Math.abs(xiSum[e] - ref.xi[e])).toBeLessThan(1e-12);
      // Per-frame xi sums back to the total, and sum_k xi_t(i,k) = gamma_{t-1}(i).
      for (let e = 0; e < topo.nnz; e++) {
        let s = 0;
        for (let t = 1; t < T; t++) s += xiFrames[t * topo.nnz + e];
        expect(Math.abs(s - xiSum[e])).toBeLessThan(1e-12);
      }
      for (let t = 1; t < T; t++)
        for (let i = 0; i < 3; i++) {
          let s = 0;
          for (let e = topo.rowStart[i]; e < topo.rowStart[i + 1]; e++) s += xiFrames[t * topo.nnz + e];
          expect(Math.abs(s - fb.gamma[(t - 1) * 3 + i])).toBeLessThan(1e-12);
        }
      const vit = viterbi(topo, m.pi, m.logEmis, T, m.trans, m.stride);
      expect(Array.from(vit.path)).toEqual(ref.best.s);
      expect(Math.abs(vit.logProb - ref.best.logp)).toBeLessThan(1e-10);
    });
  }

  it('matches brute force on a 4-state loop with a back edge (T = 7) and is invariant to emission offsets', () => {
    const topo = compileTopology(loopSuccessors(4));
    const T = 7;
    const m = randomModel(topo, T, new Rng(9), true);
    const ref = bruteForce(topo, m, T);
    const fb = forwardBackward(topo, m.pi, m.logEmis, T, m.trans, m.stride);
    expect(Math.abs(fb.logLik - ref.logLik) / Math.abs(ref.logLik)).toBeLessThan(1e-12);
    const shifted = m.logEmis.map((v) => v - 500);
    const fb2 = forwardBackward(topo, m.pi, shifted, T, m.trans, m.stride);
    expect(Math.abs(fb2.logLik - (fb.logLik - 500 * T))).toBeLessThan(1e-9);
    for (let a = 0; a < fb.gamma.length; a++)
      expect(Math.abs(fb2.gamma[a] - fb.gamma[a])).toBeLessThan(1e-12);
  });

  it('keeps scaled posteriors normalised on long sequences with sharp emissions (no underflow)', () => {
    const topo = compileTopology(loopSuccessors(5));
    const T = 5000;
    const rng = new Rng(3);
    const m = randomModel(topo, T, rng, false);
    const logEmis = Float64Array.from({ length: T * 5 }, () => -60 * rng.next());
    const fb = forwardBackward(topo, m.pi, logEmis, T, m.trans, 0);
    expect(Number.isFinite(fb.logLik)).toBe(true);
    for (let t = 0; t < T; t += 997) {
      let s = 0;
      for (let j = 0; j < 5; j++) s += fb.gamma[t * 5 + j];
      expect(Math.abs(s - 1)).toBeLessThan(1e-12);
    }
  });

  it('samples transitions with the model frequencies (chi-square) and never leaves the topology', () => {
    const topo = compileTopology(loopSuccessors(4));
    const rng = new Rng(11);
    const m = randomModel(topo, 1, rng, false);
    const T = 200_000;
    const path = samplePath(topo, m.pi, T, m.trans, 0, rng);
    const counts = new Float64Array(topo.nnz);
    const from = new Float64Array(4);
    for (let t = 1; t < T; t++) {
      const k = topo.succ[path[t - 1]].indexOf(path[t]);
      expect(k).toBeGreaterThanOrEqual(0);
      counts[topo.rowStart[path[t - 1]] + k]++;
      from[path[t - 1]]++;
    }
    let chi2 = 0;
    for (let e = 0; e < topo.nnz; e++) {
      const exp = from[topo.source[e]] * m.trans[e];
      chi2 += (counts[e] - exp) ** 2 / exp;
    }
    const df = topo.nnz - 4; // 11 edges - 4 row constraints = 7; chi2(7) 99.9% quantile = 24.3
    expect(df).toBe(7);
    expect(chi2).toBeLessThan(24.3);
  });

  it('FFBS draws paths from the exact posterior (marginals match gamma)', () => {
    const topo = compileTopology(loopSuccessors(3));
    const T = 6;
    const rng = new Rng(5);
    const m = randomModel(topo, T, rng, true);
    const fb = forwardBackward(
      topo,
      m.pi,
      m.logEmis.map((v) => v / 20),
      T,
      m.trans,
      m.stride,
    );
    const K = 20_000;
    const freq = new Float64Array(T * 3);
    for (let r = 0; r < K; r++) {
      const { path } = ffbs(
        topo,
        m.pi,
        m.logEmis.map((v) => v / 20),
        T,
        m.trans,
        m.stride,
        rng,
      );
      for (let t = 0; t < T; t++) freq[t * 3 + path[t]] += 1 / K;
    }
    for (let a = 0; a < freq.length; a++) expect(Math.abs(freq[a] - fb.gamma[a])).toBeLessThan(0.015);
  });
});

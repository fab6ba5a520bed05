/** Small random CTPLHMMs and synthetic data for the coupled-model tests. */
import { Rng } from '../../../src/core/prng.ts';
import type { CoupledSequence } from '../../../src/models/coupled-tplhmm.ts';
import { sampleCoupledStates } from '../../../src/models/coupled-tplhmm.ts';
import type { CtplhmmParams, TplhmmParams } from '../../../src/models/model-types.ts';

/** Loop topology of algorithms.md 1.1: self, next (last -> first), previous. */
export function loopSucc(N: number): number[][] {
  const succ: number[][] = [];
  for (let i = 0; i < N; i++) {
    const row = [i, (i + 1) % N];
    if (i > 0 && i - 1 !== (i + 1) % N) row.push(i - 1);
    succ.push(row);
  }
  return succ;
}

/** A TPLHMM chain with loop topology, random weights, state means 0..N-1 with the given sd. */
export function toyChain(N: number, D: number, rng: Rng, sd = 0.6, slope = 1): TplhmmParams {
  const succ = loopSucc(N);
  const W = succ.map((row) =>
    row.map((j, k) => {
      const w = [k === 0 ? 1 + 0.3 * rng.normal() : 0.3 * rng.normal()];
      for (let f = 1; f < D; f++) w.push(slope * rng.normal());
      if (j === -1) w[0] = 0;
      return w;
    }),
  );
  return {
    nStates: N,
    succ,
    means: Array.from({ length: N }, (_, j) => j),
    sds: new Array(N).fill(sd),
    pi: new Array(N).fill(1 / N),
    featureDim: D,
    W,
  };
}

export function toyCoupled(
  C: number,
  N: number,
  D: number,
  seed: number,
  uScale: number,
  sd = 0.6,
): CtplhmmParams {
  const rng = new Rng(seed);
  const chains = Array.from({ length: C }, () => toyChain(N, D, rng, sd));
  const U = chains.map((_, c) =>
    chains.map((_, d) =>
      d === c ? [] : Array.from({ length: N }, () => Array.from({ length: N }, () => uScale * rng.normal())),
    ),
  );
  return { chains, U };
}

export function toyFeatures(T: number, D: number, rng: Rng): Float64Array[] {
  const phi: Float64Array[] = [];
  let z = 0;
  for (let t = 0; t < T; t++) {
    z = 0.95 * z + 0.3 * rng.normal();
    const row = new Float64Array(D);
    row[0] = 1;
    for (let f = 1; f < D; f++) row[f] = f === 1 ? z : Math.sin(t / (7 * f));
    phi.push(row);
  }
  return phi;
}

/** Sample states then observations y = mean + sd * noise. */
export function toySequence(
  params: CtplhmmParams,
  T: number,
  rng: Rng,
  withPhi = true,
): CoupledSequence & { states: Int32Array[] } {
  const D = params.chains[0].featureDim;
  const phi = withPhi ? toyFeatures(T, D, rng) : null;
  const states = sampleCoupledStates(params, phi, T, rng);
  const obs = states.map((s, c) => {
    const ch = params.chains[c];
    return Float64Array.from(s, (j) => ch.means[j] + ch.sds[j] * rng.normal());
  });
  return { obs, phi, states };
}

/** U[c][d] with row and column means removed: the part of a coupling the softmax can identify. */
export function centredU(p: CtplhmmParams, c: number, d: number): number[] {
  const u = p.U[c][d];
  const rm = u.map((r) => r.reduce((a, b) => a + b, 0) / r.length);
  const cm = u[0].map((_, j) => u.reduce((a, r) => a + r[j], 0) / u.length);
  const all = rm.reduce((a, b) => a + b, 0) / u.length;
  return u.flatMap((r, i) => r.map((v, j) => v - rm[i] - cm[j] + all));
}

/** Pearson correlation of two equal-length arrays. */
export function corr(a: number[], b: number[]): number {
  const ma = a.reduce((x, y) => x + y, 0) / a.length;
  const mb = b.reduce((x, y) => x + y, 0) / b.length;
  let sab = 0;
  let saa = 0;
  let sbb = 0;
  for (let i = 0; i < a.length; i++) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) ** 2;
    sbb += (b[i] - mb) ** 2;
  }
  return sab / Math.sqrt(saa * sbb);
}

export const norm = (a: number[]) => Math.sqrt(a.reduce((s, v) => s + v * v, 0));

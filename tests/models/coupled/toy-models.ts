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

/**
 * The samplers' WebAssembly kernels (src/models/wasm; their bytes are checked against the source in
 * tests/core/wasm-kernels.test.ts): they run in Node, and they draw the JS loops' paths bit for bit (states,
 * streams, and the Rng's stream after them) for every model type, with and without audio features.
 */
import { readFileSync } from 'node:fs';
import { afterEach, describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import { MODEL_TYPES, parseBundle, resolveGenerator } from '../../src/models/bundle.ts';
import { sampleChainsInto, samplerChains } from '../../src/models/chain-sampler.ts';
import { ancestralPathInto, ancestralSampler } from '../../src/models/coupled/ancestral.ts';
import { compileCoupledModel } from '../../src/models/coupled-tplhmm.ts';
import type { CtplhmmParams, TplhmmParams } from '../../src/models/model-types.ts';
import { butterworthLowPass2 } from '../../src/models/posture.ts';
import {
  butter4PairKernel,
  placedCouplingCount,
  samplerKernels,
  useSamplerKernels,
} from '../../src/models/wasm/sampler-kernels.ts';
import { smoothStateMeans } from '../../src/synthesis/smooth-curve.ts';
import { synthesizeDetailed } from '../../src/synthesis/synthesize.ts';
import { randomInput } from '../synthesis/inputs.ts';

const FIXTURE = 'tests/fixtures/golden/bundle.json';
const bundle = parseBundle(readFileSync(FIXTURE, 'utf8'), FIXTURE);

afterEach(() => useSamplerKernels(true));

it('WebAssembly kernels load in Node', () => {
  expect(samplerKernels()).not.toBeNull();
  useSamplerKernels(false);
  expect(samplerKernels()).toBeNull();
});

/** A phi of T frames with features in the range the clip allows (some rows at the clip). */
function randomPhi(T: number, seed: number): Float64Array {
  const rng = new Rng(seed);
  const phi = new Float64Array(T * 6);
  for (let t = 0; t < T; t++) {
    phi[t * 6] = 1;
    for (let f = 1; f < 6; f++) phi[t * 6 + f] = Math.max(-4, Math.min(4, rng.normal(0, 2)));
  }
  return phi;
}

/** Run `draw` with the kernels on and off: the same states and the same Rng stream afterwards. */
function sameBothWays(draw: (rngs: Rng[]) => Int32Array[], nRngs: number, seed: number): void {
  const run = (on: boolean) => {
    useSamplerKernels(on);
    const rngs = Array.from({ length: nRngs }, (_, c) => new Rng(seed * 7 + c));
    const states = draw(rngs);
    return { states, after: rngs.map((r) => r.next()) };
  };
  const js = run(false);
  const wasm = run(true);
  expect(wasm.states).toEqual(js.states);
  expect(wasm.after).toEqual(js.after);
}

describe('kernels draw the JS paths', () => {
  const T = 3000;
  const phi = randomPhi(T + 40, 3);
  for (const key of ['a:high', 'fricative:low', 'sil']) {
    const entry = resolveGenerator(bundle, key).entry;
    it(`coupled sampler, ${key}, with and without phi, at offsets`, () => {
      const s = ancestralSampler(compileCoupledModel(entry.ctplhmm as CtplhmmParams).structure);
      expect(s.loop6).toBe(true);
      for (const [seed, withPhi, from, len] of [
        [1, true, 0, T],
        [2, true, 37, 500],
        [3, false, 0, 800],
        [4, true, 5, 4],
      ] as const) {
        sameBothWays(
          ([rng]) => {
            const out = Array.from({ length: 6 }, () => new Int32Array(len + 3));
            ancestralPathInto(
              s,
              withPhi ? phi : null,
              from,
              6,
              len,
              rng,
              seed % 2 ? null : [0, 1, 2, 3, 0, 1],
              out,
              2,
            );
            return out;
          },
          1,
          seed,
        );
      }
    });
    it(`independent TPLHMM chains, ${key}`, () => {
      const chains = samplerChains((entry.sway!.tplhmm as { chains: TplhmmParams[] }).chains);
      for (const [seed, a, len] of [
        [5, 0, T],
        [6, 31, 200],
      ] as const)
        sameBothWays(
          (rngs) => {
            const out = Array.from({ length: 6 }, () => new Int32Array(a + len));
            sampleChainsInto(chains, phi, 6, len, rngs, null, out, a);
            return out;
          },
          6,
          seed,
        );
    });
  }
});

it('synthesis is bit-identical with and without the kernels', () => {
  const input = randomInput(12, 17);
  for (const model of MODEL_TYPES)
    for (const features of [true, false]) {
      const run = (on: boolean) => {
        useSamplerKernels(on);
        const d = synthesizeDetailed(
          bundle,
          { phones: input.phones, features: features ? input.features : undefined },
          { model, seed: 9 },
        );
        return [...d.states, ...d.streams];
      };
      expect(run(true), `${model}, features ${features}`).toEqual(run(false));
    }
});

it('generators with the same coupling share one copy of its tables in the kernel', () => {
  const input = randomInput(12, 17);
  const used = (b: typeof bundle) =>
    new Set(synthesizeDetailed(b, input, { model: 'ctplhmm', seed: 3 }).segments.map((s) => s.key));
  // Every generator's coupling moved alike (a coupling no earlier test placed): one new copy for all.
  const shifted = structuredClone(bundle);
  for (const g of Object.values(shifted.generators))
    if (g.ctplhmm) (g.ctplhmm as CtplhmmParams).U[0][1][0][0] += 0.25;
  const before = placedCouplingCount();
  const keys = used(shifted);
  expect(keys.size).toBeGreaterThan(3);
  expect(placedCouplingCount() - before).toBe(1);
  // One generator with a coupling of its own gets its own copy, and draws the JS path with it.
  const one = structuredClone(shifted);
  const key = [...keys].find((k) => one.generators[k]?.ctplhmm)!;
  (one.generators[key].ctplhmm as CtplhmmParams).U[0][1][0][0] += 0.5;
  used(one);
  expect(placedCouplingCount() - before).toBe(2);
  const run = (on: boolean) => {
    useSamplerKernels(on);
    return synthesizeDetailed(one, input, { model: 'ctplhmm', seed: 3 }).states;
  };
  expect(run(true)).toEqual(run(false));
});

it('the smoothing kernel gives the JS curve, with and without the added track, at every length', () => {
  const rng = new Rng(4);
  for (const n of [4, 5, 6, 9, 40, 1000]) {
    const steps = Float64Array.from({ length: n }, (_, t) => (t % 7 < 3 ? 1.5 : -0.25 * (t % 5)));
    const flat = new Float64Array(n).fill(2.5);
    const add = Float64Array.from({ length: n }, () => rng.normal(0, 1));
    for (const values of [steps, flat])
      for (const plus of [null, add]) {
        const run = (on: boolean) => {
          useSamplerKernels(on);
          return smoothStateMeans(values, new Float64Array(n), plus);
        };
        expect(run(true), `n ${n}`).toEqual(run(false));
      }
  }
});

it('the Butterworth kernel gives the JS pair filter bit for bit, and runs where the kernels do', () => {
  const rng = new Rng(6);
  for (const n of [2, 3, 5, 200, 7500]) {
    const a = Float64Array.from({ length: n }, (_, t) => Math.sin(t / 4) * 3 + rng.normal(0, 0.5));
    const b = Float64Array.from({ length: n }, (_, t) => (t % 9 < 4 ? 2 : -1));
    const add = Float64Array.from({ length: n }, () => rng.normal(0, 1));
    const run = (on: boolean) => {
      useSamplerKernels(on);
      const oa = new Float64Array(n);
      const ob = new Float64Array(n);
      butterworthLowPass2(a, b, 7, 125, oa, ob, add, null);
      return [oa, ob];
    };
    expect(run(true), `n ${n}`).toEqual(run(false));
  }
  useSamplerKernels(true);
  expect(butter4PairKernel(new Float64Array(16), 8, new Float64Array(8))).toBe(samplerKernels() !== null);
  expect(samplerKernels()).not.toBeNull();
});

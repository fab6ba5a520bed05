/** Malformed coupled parameters and sequences are rejected with a FormatError that names the place. */
import { describe, expect, it } from 'vitest';
import { FormatError } from '../../../src/core/errors.ts';
import { Rng } from '../../../src/core/prng.ts';
import {
  compileCoupledModel,
  coupledLogLikelihood,
  initCoupled,
  trainCoupled,
} from '../../../src/models/coupled-tplhmm.ts';
import { toyCoupled, toySequence } from './toy-models.ts';

function errorOf(fn: () => unknown): FormatError {
  try {
    fn();
  } catch (e) {
    if (e instanceof FormatError) return e;
    throw e;
  }
  throw new Error('no error thrown');
}

describe('coupled model input checks', () => {
  const good = toyCoupled(2, 3, 3, 81, 1);

  it('rejects a U table of the wrong shape, naming its JSON path', () => {
    const bad = structuredClone(good);
    bad.U[0][1] = bad.U[0][1].slice(0, 2);
    expect(errorOf(() => compileCoupledModel(bad)).message).toMatch(/U\[0\]\[1\].*3 rows/);
  });

  it('rejects a successor outside the chain and a non-finite weight', () => {
    const bad = structuredClone(good);
    bad.chains[1].succ[2] = [2, 7];
    expect(errorOf(() => initCoupled(bad.chains)).message).toMatch(/chains\[1\]\.succ\[2\]\[1\]/);
    const bad2 = structuredClone(good);
    bad2.chains[0].W[1][0][2] = Number.NaN;
    expect(errorOf(() => compileCoupledModel(bad2)).message).toMatch(/W\[1\]\[0\]\[2\].*finite/);
  });

  it('rejects sequences with missing streams, unequal lengths or NaN, naming the sequence', () => {
    const seq = toySequence(good, 20, new Rng(82));
    const short = { obs: [seq.obs[0], seq.obs[1].subarray(0, 10)], phi: seq.phi };
    const nan = {
      obs: [seq.obs[0], Float64Array.from(seq.obs[1], (v, t) => (t === 5 ? Number.NaN : v))],
      phi: seq.phi,
    };
    const opts = { rng: new Rng(83), iterations: 1 };
    expect(errorOf(() => trainCoupled(good, [seq, short], opts)).message).toMatch(
      /CoupledSequence\[1\].*obs\[1\].*length 20/,
    );
    expect(errorOf(() => trainCoupled(good, [nan], opts)).message).toMatch(
      /CoupledSequence\[0\].*obs\[1\]\[5\]/,
    );
    expect(
      errorOf(() =>
        coupledLogLikelihood(good, { obs: [seq.obs[0]], phi: null }, { particles: 4, rng: new Rng(1) }),
      ).message,
    ).toMatch(/one observation array per stream \(2\)/);
  });

  it('skips empty segments instead of failing', () => {
    const seq = toySequence(good, 30, new Rng(84));
    const empty = { obs: [new Float64Array(0), new Float64Array(0)], phi: [] };
    const res = trainCoupled(good, [seq, empty], { rng: new Rng(85), iterations: 1, burnIn: 2, samples: 2 });
    expect(res.log).toHaveLength(1);
  });
});

import { afterAll, describe, expect, it } from 'vitest';
import { GENERATOR_KEYS } from '../../src/core/phonemes.ts';
import { serializeBundle } from '../../src/models/bundle.ts';
import { templateByName } from '../../src/models/emission-templates.ts';
import { poolExecutor, splitByLength } from '../../src/models/node/carried-executor.ts';
import { WorkerPool } from '../../src/models/node/worker-pool.ts';
import { chooseSwitchingLhmm, trainSwitchingLhmm } from '../../src/models/switching-chains.ts';
import {
  carriedEpisode,
  serialExecutor,
  trainCarriedBundle,
  trainCarriedBundleWith,
} from '../../src/models/train-carried.ts';
import { fitNormalization } from '../../src/models/context-features.ts';
import { syntheticEpisode } from './synthetic-episodes.ts';

// Carried training's units are pure functions of their inputs, so running them on worker threads (in
// whatever order they finish) must give the serial bundle byte for byte.

const eps = [syntheticEpisode(410, 6), syntheticEpisode(411, 5, 's2')];
const episodes = eps.map((e) => e.episode);
const features = eps.map((e) => e.features);
const prov = { trainingSubjects: ['synthetic'], date: '2026-01-01T00:00:00.000Z' };

/** The bundle's JSON without its training time (the only field that may differ between runs). */
function text(b: ReturnType<typeof trainCarriedBundle>['bundle']): string {
  return serializeBundle({ ...b, provenance: { ...b.provenance, trainingSeconds: 0 } });
}

describe('carried training on worker threads', () => {
  const pool = new WorkerPool(new URL('../../src/models/node/train-worker.ts', import.meta.url), 2);
  afterAll(() => pool.close());
  const serial = text(trainCarriedBundle(episodes, features, { seed: 5, quick: true }, prov).bundle);

  it('gives the serial bundle byte for byte (pool executor, 2 workers, 2 or 3 E-step shards)', async () => {
    const fit = await trainCarriedBundleWith(
      episodes,
      features,
      { seed: 5, quick: true },
      prov,
      poolExecutor(pool),
    );
    expect(text(fit.bundle)).toBe(serial);
    // Three E-step shards (this thread and both workers): the concatenated examples keep the order.
    const three = await trainCarriedBundleWith(
      episodes,
      features,
      { seed: 5, quick: true },
      prov,
      poolExecutor(pool, 2),
    );
    expect(text(three.bundle)).toBe(serial);
  }, 180_000);

  it('gives the serial bundle with the serial executor', async () => {
    const fit = await trainCarriedBundleWith(
      episodes,
      features,
      { seed: 5, quick: true },
      prov,
      serialExecutor,
    );
    expect(text(fit.bundle)).toBe(serial);
  }, 120_000);
});

describe('template choice', () => {
  it("goes on from the winner's short run exactly as a fresh full run of that template", () => {
    const norm = fitNormalization(features);
    const seqs = episodes.map((ep, i) => {
      const e = carriedEpisode(ep, features[i], norm);
      return { y: e.shake[0], group: e.group, phi: e.phi };
    });
    const templates = ['sine8x5', 'sine12x7'].map((n) => templateByName(n)!);
    for (const maxIter of [30, 12, 5]) {
      const chosen = chooseSwitchingLhmm(seqs, GENERATOR_KEYS.length, { maxIter }, templates);
      const t = templateByName(chosen.template)!;
      const fresh = trainSwitchingLhmm(t, seqs, GENERATOR_KEYS.length, { maxIter });
      expect(chosen.history).toEqual(fresh.history);
      expect(chosen.rows).toEqual(fresh.rows);
      expect(chosen.gains).toEqual(fresh.gains);
      expect(chosen.chain).toEqual(fresh.chain);
      expect(chosen.logLik).toBe(fresh.logLik);
    }
  });
});

describe('splitByLength', () => {
  it('cuts consecutive ranges of about equal total length, every index in one range', () => {
    expect(splitByLength([5, 5, 5, 5], 2)).toEqual([0, 2, 4]);
    expect(splitByLength([10, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1], 2)).toEqual([0, 1, 11]);
    expect(splitByLength([3], 3)).toEqual([0, 1, 1, 1]);
    expect(splitByLength([], 2)).toEqual([0, 0, 0]);
  });
});

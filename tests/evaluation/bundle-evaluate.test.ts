import { describe, expect, it } from 'vitest';
import { extractFeatures } from '../../src/analysis/features.ts';
import { generateEpisode } from '../../src/corpus/simulator/generate.ts';
import { defaultParams } from '../../src/corpus/simulator/params.ts';
import { bundleAccess } from '../../src/evaluation/bundle-access.ts';
import { evaluate } from '../../src/evaluation/evaluate.ts';
import { trainBundle } from '../../src/models/train-bundle.ts';
import { readCorpus } from '../../src/corpus/node/corpus-reader.ts';

// A tiny simulated corpus and a tiny quick bundle trained here: the whole pipeline with the real models.
describe('evaluate with a bundle trained in the test', () => {
  const params = defaultParams(5);
  const train = [0, 1, 2, 3].map((i) => generateEpisode(params, i % 2 ? 's1' : 's2', i).episode);
  const test = [0, 1].map((i) => generateEpisode(params, 's3', i).episode);
  const trainFeats = train.map((e) => extractFeatures(e.audio, { fps: e.motion.fps }));
  const testFeats = test.map((e) => extractFeatures(e.audio, { fps: e.motion.fps }));
  const bundle = trainBundle(
    train,
    trainFeats,
    { seed: 1, quick: true, minSegments: 1, minFrames: 20 },
    { trainingSubjects: ['s1', 's2'] },
  );
  const opts = {
    seeds: [1, 2],
    outputs: ['means', 'smooth'] as ('means' | 'smooth')[],
    ptRules: ['fractional' as const],
    permutations: 19,
    dependencyMinFrames: 100,
    figureEpisodes: 1,
  };

  it('is deterministic for a seed and produces every table', () => {
    const a = evaluate(test, testFeats, bundleAccess(bundle), opts);
    const b = evaluate(test, testFeats, bundleAccess(bundle), opts);
    expect(JSON.stringify({ ...a, timings: null })).toBe(JSON.stringify({ ...b, timings: null }));
    const t = a.table1.find((x) => x.output === 'means')!;
    for (const m of ['lhmm', 'tplhmm', 'ctplhmm'] as const) {
      for (const f of ['frequency', 'amplitude', 'energy'] as const) {
        expect(Number.isFinite(t.systems[m]![f].mean)).toBe(true);
        expect(t.systems[m]![f].mean).toBeGreaterThanOrEqual(0);
      }
    }
    expect(t.systems.still!.frequency.mean).toBeCloseTo(1, 12);
    expect(a.figures[0].synth.ctplhmm!.length).toBe(2);
    expect(a.dependency!.real.generators.length).toBeGreaterThan(0);
  });

  it('accepts another corpus in the documented formats (the hand-made one: BVH, 100 fps CSV, UTF-16 TextGrids)', async () => {
    const c = await readCorpus(new URL('../fixtures/handmade-corpus', import.meta.url).pathname, {
      subjects: ['s01'],
    });
    const feats = c.episodes.map((e) => extractFeatures(e.audio, { fps: e.motion.fps }));
    // Its episodes last 0.7-1 s: analyse with 0.5 s windows; with the default 1 s most realizations are skipped.
    const r = evaluate(c.episodes, feats, bundleAccess(bundle), {
      ...opts,
      window: { policy: 'context', minSeconds: 0.5 },
    });
    expect(r.counts.episodes).toBe(3);
    expect(r.counts.realizations).toBeGreaterThan(0);
    expect(Number.isFinite(r.table1[0].systems.ctplhmm!.frequency.mean)).toBe(true);
    const skipped = evaluate(c.episodes, feats, bundleAccess(bundle), { ...opts, outputs: ['means'] });
    expect(skipped.counts.skipped).toBeGreaterThan(0);
    expect(skipped.counts.realizations).toBeLessThan(r.counts.realizations);
  });
});

import { describe, expect, it } from 'vitest';
import { evaluateGenerator } from '../../src/models/evaluate-generators.ts';
import { tplhmmLogLik } from '../../src/models/tp-loop-hmm.ts';
import { prepareSegments } from '../../src/models/train-bundle.ts';
import { smallBundle } from './bundle-fixture.ts';
import { syntheticEpisode } from './synthetic-episodes.ts';

describe('held-out likelihood of a generator (evaluate-generators.ts)', () => {
  const bundle = smallBundle();
  const held = syntheticEpisode(300, 12, 's3');
  const { segments } = prepareSegments([held.episode], [held.features], bundle.features.normalization);
  const key = 'sil';
  const segs = segments.filter((s) => s.key === key);
  const entry = bundle.generators[key];

  it('reports the CTPLHMM by AIS: exact (= its own chains as TPLHMMs) when U = 0', () => {
    expect(segs.length).toBeGreaterThan(0);
    const zeroU = {
      ...entry,
      ctplhmm: {
        ...entry.ctplhmm!,
        U: entry.ctplhmm!.U.map((row) => row.map((u) => u.map((r) => r.map(() => 0)))),
      },
    };
    const r = evaluateGenerator(zeroU, segs, 10, 1);
    let exact = 0;
    for (let c = 0; c < 6; c++)
      exact += tplhmmLogLik(
        zeroU.ctplhmm.chains[c],
        segs.map((s) => ({ y: s.motion[c], phi: s.phi })),
      );
    // (the coupled code computes the chain likelihoods its own way: agreement to ~1e-8, not bits)
    expect(Math.abs(r.ctplhmm! - exact) / Math.abs(exact)).toBeLessThan(1e-6);
  });

  it('gives exact LHMM / TPLHMM figures and a finite coupled one; levels = 0 skips the coupled model', () => {
    const r = evaluateGenerator(entry, segs, 10, 1);
    expect(Number.isFinite(r.lhmm) && Number.isFinite(r.tplhmm) && Number.isFinite(r.ctplhmm!)).toBe(true);
    expect(r.frames).toBe(segs.reduce((a, s) => a + s.motion[0].length, 0));
    expect(evaluateGenerator(entry, segs, 0, 1).ctplhmm).toBeNull();
  });
});

import { describe, expect, it } from 'vitest';
import { GENERATOR_KEYS } from '../../src/core/phonemes.ts';
import { delayGroup } from '../../src/models/train-carried.ts';
import { delaySegments, planSegments } from '../../src/synthesis/synthesize.ts';

describe('phone lag: generators switch as late as the body answers', () => {
  const SIL = GENERATOR_KEYS.indexOf('sil');
  it('delayGroup reads the generator sequence lag frames late, silence before', () => {
    const g = Int32Array.from([5, 5, 7, 7, 7, 3]);
    expect(Array.from(delayGroup(g, 2))).toEqual([SIL, SIL, 5, 5, 7, 7]);
    expect(delayGroup(g, 0)).toBe(g);
  });
  it('delaySegments shifts the phone plan within the input, merging runs of one key', () => {
    const plan = planSegments(
      [
        { label: 'sil', intensity: null, start: 0, end: 0.08 },
        { label: 'a', intensity: 'high', start: 0.08, end: 0.2 },
        { label: 'fricative', intensity: 'high', start: 0.2, end: 0.4 },
      ],
      125,
    );
    const T = plan[plan.length - 1].b;
    const d = delaySegments(plan, 12, T);
    expect(d[0]).toEqual({ key: 'sil', a: 0, b: plan[0].b + 12 });
    expect(d.slice(1)).toEqual(
      plan.slice(1).map((g) => ({ key: g.key, a: g.a + 12, b: Math.min(T, g.b + 12) })),
    );
    expect(d[d.length - 1].b).toBe(T);
    expect(delaySegments(plan, 0, T)).toEqual(plan);
  });
});

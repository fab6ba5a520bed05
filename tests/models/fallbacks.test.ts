import { describe, expect, it } from 'vitest';
import { GENERATOR_KEYS } from '../../src/core/phonemes.ts';
import { decideFallbacks } from '../../src/models/train-generators.ts';

describe('generator fallbacks', () => {
  it('uses the same phone at the other intensity, then silence, and trains the rest', () => {
    const stats = new Map<string, { segments: number; frames: number }>();
    for (const k of GENERATOR_KEYS) stats.set(k, { segments: 10, frames: 1000 });
    stats.set('a:high', { segments: 2, frames: 900 }); // too few segments
    stats.set('grunt:low', { segments: 5, frames: 100 }); // too few frames
    stats.set('grunt:high', { segments: 0, frames: 0 }); // both intensities missing -> silence
    stats.delete('cackle:low');
    const { trained, fallbacks } = decideFallbacks(stats, 3, 250);
    const to = Object.fromEntries(fallbacks.map((f) => [f.key, f.to]));
    expect(to).toEqual({
      'a:high': 'a:low',
      'grunt:low': 'sil',
      'grunt:high': 'sil',
      'cackle:low': 'cackle:high',
    });
    expect(trained.length + fallbacks.length).toBe(23);
    expect(fallbacks.find((f) => f.key === 'grunt:low')!.reason).toMatch(/5 segments \/ 100 frames/);
  });

  it('falls back to the richest generator when silence is missing, and fails when nothing has data', () => {
    const stats = new Map([['e:low', { segments: 9, frames: 900 }]]);
    const { trained, fallbacks } = decideFallbacks(stats, 3, 250);
    expect(trained).toEqual(['e:low']);
    expect(fallbacks.find((f) => f.key === 'sil')!.to).toBe('e:low');
    expect(fallbacks.find((f) => f.key === 'e:high')!.to).toBe('e:low');
    expect(() => decideFallbacks(new Map(), 3, 250)).toThrow(/no generator/);
  });
});

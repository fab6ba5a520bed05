/** One small trained bundle shared by the bundle and synthesis tests (quick settings, synthetic episodes). */
import type { Bundle } from '../../src/models/bundle.ts';
import { trainBundle } from '../../src/models/train-bundle.ts';
import { syntheticEpisode } from './synthetic-episodes.ts';

let cached: Bundle | null = null;
export function smallBundle(): Bundle {
  if (cached) return cached;
  const eps = Array.from({ length: 4 }, (_, i) => syntheticEpisode(100 + i, 15, i < 2 ? 's1' : 's2'));
  cached = trainBundle(
    eps.map((e) => e.episode),
    eps.map((e) => e.features),
    { seed: 7, quick: true },
    {
      trainingSubjects: ['s1', 's2'],
      corpus: { name: 'synthetic test episodes', seed: 100, path: null },
      date: '2026-01-01T00:00:00Z',
    },
  );
  return cached;
}

import { describe, expect, it } from 'vitest';
import { episodeTakes, generateEpisode } from '../../src/corpus/simulator/generate.ts';
import { defaultParams } from '../../src/corpus/simulator/params.ts';
import { table1Floor } from '../../src/evaluation/table1-floor.ts';

describe('Table 1 floor (other takes of a simulated laugh)', () => {
  const params = defaultParams(1);
  const takes = [0, 1].map((i) => episodeTakes(params, 's3', i, 2));

  it("the first take is the corpus's own motion, and the other takes differ from it", () => {
    const ep = generateEpisode(params, 's3', 0).episode;
    expect(takes[0].motion.streams).toEqual(ep.motion.streams);
    expect(takes[0].phones.map((p) => p.label)).toEqual(ep.phones.map((p) => p.label));
    const d = takes[0].redrawn[0].streams[3].reduce(
      (a, v, k) => a + Math.abs(v - takes[0].motion.streams[3][k]),
      0,
    );
    expect(d).toBeGreaterThan(0);
  });

  it('scores a take against itself as 0 and another take above 0', () => {
    const same = table1Floor(takes.map((t) => ({ ...t, redrawn: [t.motion] })));
    expect(same.frequency.mean).toBe(0);
    expect(same.amplitude.mean).toBe(0);
    expect(same.energy.mean).toBe(0);
    const other = table1Floor(takes);
    expect(other.episodes).toBe(2);
    expect(other.pairs).toBe(4);
    for (const f of ['frequency', 'amplitude', 'energy'] as const) {
      expect(other[f].mean).toBeGreaterThan(0);
      expect(Number.isFinite(other[f].std)).toBe(true);
    }
    expect(Object.keys(other.perStream)).toHaveLength(6);
  });
});

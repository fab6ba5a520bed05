import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import { assign, choosePattern, patternCount } from '../../src/study/assignment.ts';
import { makeManifest } from './fixture.ts';

describe('pairwise assignment', () => {
  const m = makeManifest('pairwise', 5);
  it('shows every sample once with both of its stimuli, reproducibly', () => {
    for (let p = 1; p <= 50; p++) {
      const a = assign(m, p);
      expect(a).toEqual(assign(m, p));
      expect(a.trials.map((t) => t.sampleId).sort()).toEqual(m.samples.map((s) => s.id).sort());
      for (const t of a.trials) {
        const s = m.samples.find((x) => x.id === t.sampleId)!;
        expect([...t.stimuli].sort()).toEqual(s.stimuli.map((x) => x.id).sort());
      }
    }
  });
  it('randomises left/right and order across participants (not constant)', () => {
    let focusLeft = 0;
    const firsts = new Set<string>();
    const n = 400;
    for (let p = 1; p <= n; p++) {
      const a = assign(m, p);
      firsts.add(a.trials[0].sampleId);
      for (const t of a.trials) if (t.stimuli[0].endsWith('ctplhmm')) focusLeft++;
    }
    const share = focusLeft / (5 * n);
    // Binomial(2000, 0.5): sd 0.011; 4 sd either way.
    expect(Math.abs(share - 0.5)).toBeLessThan(0.045);
    expect(firsts.size).toBe(5);
  });
});

describe('Likert counterbalancing (property)', () => {
  it('every clip is evaluated equally often (within one per pattern), whatever the arrival and drop-out order', () => {
    for (const [samples, seed] of [
      [5, 1],
      [4, 2],
      [7, 3],
    ] as const) {
      const m = makeManifest('likert', samples);
      const K = patternCount(m);
      expect(K).toBe(2);
      const rng = new Rng(seed);
      // Each arrival: counts = finished + active; some participants abandon (stop counting).
      const active: number[] = [];
      const finishedByPattern = new Array(K).fill(0);
      const clipCounts = new Map<string, number>();
      for (let p = 1; p <= 300; p++) {
        const counts = finishedByPattern.map((f, g) => f + active.filter((x) => x === g).length);
        const g = choosePattern(counts);
        const a = assign(m, p, g);
        expect(a.pattern).toBe(g);
        // Every sample once, in one condition.
        expect(a.trials.map((t) => t.sampleId).sort()).toEqual(m.samples.map((s) => s.id).sort());
        active.push(g);
        // Resolve a random earlier participant: finishes (70%) or abandons.
        if (active.length > 3) {
          const i = rng.int(active.length);
          const [h] = active.splice(i, 1);
          if (rng.next() < 0.7) {
            finishedByPattern[h]++;
            for (const t of assign(m, 0, h).trials)
              clipCounts.set(t.stimuli[0], (clipCounts.get(t.stimuli[0]) ?? 0) + 1);
          }
        }
      }
      for (const g of active) {
        finishedByPattern[g]++;
        for (const t of assign(m, 0, g).trials)
          clipCounts.set(t.stimuli[0], (clipCounts.get(t.stimuli[0]) ?? 0) + 1);
      }
      // All 2 x samples clips were shown; counts per clip = finished participants of its pattern.
      expect(clipCounts.size).toBe(2 * samples);
      const c = [...clipCounts.values()];
      // Abandons are refilled, so finished counts per pattern stay close (a handful of in-flight sessions).
      expect(Math.max(...c) - Math.min(...c)).toBeLessThanOrEqual(4);
      // And every participant sees both conditions when there are >= 2 samples.
      const a = assign(m, 1, 0);
      const conds = new Set(a.trials.map((t) => t.stimuli[0].replace(/^x\d+\d/, '')));
      expect(conds.size).toBe(2);
    }
  });

  it('with no drop-outs the per-clip counts differ by at most one', () => {
    const counts = [0, 0];
    for (let p = 1; p <= 81; p++) counts[choosePattern(counts)]++;
    expect(counts).toEqual([41, 40]);
  });
});

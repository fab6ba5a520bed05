import { describe, expect, it } from 'vitest';
import {
  CONTEXT_DIM,
  contextFeatures,
  fitNormalization,
  neutralContext,
} from '../../src/models/context-features.ts';
import { syntheticEpisode } from './synthetic-episodes.ts';

describe('context features phi_t', () => {
  const { features } = syntheticEpisode(5, 6);
  const norm = fitNormalization([features]);

  it('z-scores the training data (mean 0, sd 1 on voiced pitch and on energy) with a bias first', () => {
    const phi = contextFeatures(features, norm);
    const n = features.pitchHz.length;
    let se = 0;
    let se2 = 0;
    let sp = 0;
    let sp2 = 0;
    let nv = 0;
    for (let t = 0; t < n; t++) {
      expect(phi[t * CONTEXT_DIM]).toBe(1);
      se += phi[t * CONTEXT_DIM + 2];
      se2 += phi[t * CONTEXT_DIM + 2] ** 2;
      if (features.pitchHz[t] > 0) {
        nv++;
        sp += phi[t * CONTEXT_DIM + 1];
        sp2 += phi[t * CONTEXT_DIM + 1] ** 2;
      } else expect(phi[t * CONTEXT_DIM + 1]).toBe(0);
    }
    expect(Math.abs(se / n)).toBeLessThan(0.02);
    expect(Math.abs(se2 / n - 1)).toBeLessThan(0.05);
    expect(Math.abs(sp / nv)).toBeLessThan(0.02);
    expect(Math.abs(sp2 / nv - 1)).toBeLessThan(0.05);
  });

  it('gives the same vectors for a slice as for the whole recording (deltas included)', () => {
    const whole = contextFeatures(features, norm);
    for (const [a, b] of [
      [0, 10],
      [1, 2],
      [100, 237],
      [700, 750],
    ]) {
      const part = contextFeatures(features, norm, a, b);
      expect(Array.from(part)).toEqual(Array.from(whole.subarray(a * CONTEXT_DIM, b * CONTEXT_DIM)));
    }
    // Beyond the recording: the neutral vector.
    const over = contextFeatures(features, norm, 748, 760);
    expect(Array.from(over.subarray(2 * CONTEXT_DIM))).toEqual(Array.from(neutralContext(10)));
  });
});

import { describe, expect, it } from 'vitest';
import {
  frameGenerators,
  PULSE_LOSS_ROWS,
  pulseLosses,
  switchingViterbi,
} from '../../src/evaluation/pulse-losses.ts';
import { resolveGenerator } from '../../src/models/bundle.ts';
import { trainCarriedBundle } from '../../src/models/train-carried.ts';
import { smallBundle } from '../models/bundle-fixture.ts';
import { syntheticEpisode } from '../models/synthetic-episodes.ts';

const eps = [syntheticEpisode(410, 10), syntheticEpisode(411, 10)];
const bundle = trainCarriedBundle(
  eps.map((e) => e.episode),
  eps.map((e) => e.features),
  { seed: 3, quick: true },
  { trainingSubjects: ['synthetic'] },
).bundle;

describe('pulse losses', () => {
  it('the switching Viterbi path gives back a signal drawn from the chains state by state', () => {
    const ep = eps[0].episode;
    const T = ep.motion.streams[0].length;
    const gens = frameGenerators(bundle, ep, T);
    expect(gens.length).toBe(T);
    expect(new Set(gens).size).toBeGreaterThan(2);
    for (const c of [0, 3]) {
      const chainAt = (t: number) => resolveGenerator(bundle, gens[t]).entry.lhmm!.chains[c];
      // A path round the loop, 6 frames per state, and the state means of each frame's generator.
      const succ = chainAt(0).succ;
      const path = new Int32Array(T);
      for (let t = 1; t < T; t++) path[t] = t % 6 === 0 ? succ[path[t - 1]][1] : path[t - 1];
      const signal = Float64Array.from(path, (s, t) => chainAt(t).means[s]);
      const v = switchingViterbi(bundle, c, signal, gens);
      let same = 0;
      for (let t = 0; t < T; t++) if (v.means[t] === signal[t]) same++;
      expect(same / T).toBeGreaterThan(0.97);
    }
  });

  it('reports every band relative to the real shake, and refuses a restart bundle', () => {
    const out = pulseLosses(
      bundle,
      eps.map((e) => e.episode),
      eps.map((e) => e.features),
      [0, 3],
      { seed: 2 },
    );
    expect(out.map((s) => s.stream)).toEqual([0, 3]);
    for (const s of out) {
      expect(s.ratio.real.every((x) => x === 1)).toBe(true);
      for (const row of PULSE_LOSS_ROWS) expect(s.ratio[row].every(Number.isFinite)).toBe(true);
      expect(s.realPower.some((p) => p > 0)).toBe(true);
      // The best path explains most of the shake; its smooth curve only takes power off the top bands.
      expect(s.viterbiResidual).toBeLessThan(1);
      expect(s.ratio.viterbiSmooth[3]).toBeLessThan(s.ratio.viterbi[3]);
      expect(s.changesPerSecond.viterbi).toBeGreaterThan(0);
      expect(s.changesPerSecond.sampled).toBeGreaterThan(0);
    }
    const restart = smallBundle();
    expect(restart.chainState).toBe('restart');
    expect(() => pulseLosses(restart, [eps[0].episode], [eps[0].features], [0])).toThrow(/carried/);
  });
});

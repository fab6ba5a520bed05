/**
 * A tiny planner trained in-test on a few simulated episodes (the simulator's own seeded generator,
 * audio analysed by extractFeatures), so the planner tests need no corpus on disk.
 */
import { extractFeatures } from '../../src/analysis/features.ts';
import { generateEpisode } from '../../src/corpus/simulator/generate.ts';
import { defaultParams } from '../../src/corpus/simulator/params.ts';
import type { PlannerModel } from '../../src/planner/planner-model.ts';
import { type PlannerTrainingEpisode, trainPlanner } from '../../src/planner/train-planner.ts';

let cached: { episodes: PlannerTrainingEpisode[]; model: PlannerModel } | null = null;

export function tinyPlanner(): { episodes: PlannerTrainingEpisode[]; model: PlannerModel } {
  if (cached) return cached;
  const params = defaultParams(11);
  const episodes: PlannerTrainingEpisode[] = [];
  for (const subject of ['s1', 's2'])
    for (let i = 0; i < 12; i++) {
      const { episode } = generateEpisode(params, subject, i);
      episodes.push({ subject, phones: episode.phones, features: extractFeatures(episode.audio) });
    }
  cached = {
    episodes,
    model: trainPlanner(episodes, { levels: 3, minClassCount: 15, source: 'tiny simulated' }),
  };
  return cached;
}

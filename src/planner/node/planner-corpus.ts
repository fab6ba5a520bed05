/**
 * Node-only: a corpus's transcriptions with their audio features (cached like the motion training's,
 * models/node/feature-cache.ts), as the planner trainer and its report take them.
 */
import { extractFeatures } from '../../analysis/features.ts';
import { readCorpus } from '../../corpus/node/corpus-reader.ts';
import { audioChecksum, FeatureCache } from '../../models/node/feature-cache.ts';
import type { PlannerTrainingEpisode } from '../train-planner.ts';

export async function readPlannerCorpus(
  dir: string,
  subjects?: readonly string[],
): Promise<(PlannerTrainingEpisode & { id: string })[]> {
  const corpus = await readCorpus(dir, subjects ? { subjects } : {});
  const cache = new FeatureCache();
  return corpus.episodes.map((ep) => {
    const sum = audioChecksum(ep);
    let features = cache.get(ep, sum);
    if (!features) {
      features = extractFeatures(ep.audio, { source: `${ep.subject}/${ep.id}.wav` });
      cache.set(ep, features, sum);
    }
    return { subject: ep.subject, id: ep.id, phones: ep.phones, features };
  });
}

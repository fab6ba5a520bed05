/**
 * The objective evaluation's run time for the whole test subject (simulated s3, 54 episodes): the same
 * evaluate() the CLI runs (3 seeds, outputs means+smooth, PT rules fractional+integer+mbest, 999
 * circular shifts), with models/default.json when it exists, else a quick bundle trained here on 30
 * episodes of s1/s2 (its training time is not counted). --quick: 12 test episodes, 1 seed, 199 shifts.
 */
import { existsSync, readFileSync } from 'node:fs';
import { extractFeatures } from '../../src/analysis/features.ts';
import { generateEpisode } from '../../src/corpus/simulator/generate.ts';
import { defaultParams } from '../../src/corpus/simulator/params.ts';
import { bundleAccess } from '../../src/evaluation/bundle-access.ts';
import { evaluate } from '../../src/evaluation/evaluate.ts';
import { type Bundle, parseBundle } from '../../src/models/bundle.ts';
import { trainBundle } from '../../src/models/train-bundle.ts';
import { type Bench, timeIt } from './bench-api.ts';

const bench: Bench = async ({ quick }) => {
  const params = defaultParams(1);
  const nTest = quick ? 12 : 54;
  const test = Array.from({ length: nTest }, (_, i) => generateEpisode(params, 's3', i).episode);
  const feats = test.map((e) => extractFeatures(e.audio, { fps: e.motion.fps }));
  let bundle: Bundle;
  let source: string;
  if (existsSync('models/default.json')) {
    bundle = parseBundle(readFileSync('models/default.json', 'utf8'), 'models/default.json');
    source = 'models/default.json';
  } else {
    const train = Array.from(
      { length: 30 },
      (_, i) => generateEpisode(params, i % 2 ? 's1' : 's2', i).episode,
    );
    const tf = train.map((e) => extractFeatures(e.audio, { fps: e.motion.fps }));
    bundle = trainBundle(train, tf, { seed: 1, quick: true }, { trainingSubjects: ['s1', 's2'] });
    source = 'a quick bundle trained in the bench on 30 episodes';
  }
  const frames = test.reduce((a, e) => a + e.motion.streams[0].length, 0);
  const opts = quick ? { seeds: [1], permutations: 199 } : { seeds: [1, 2, 3], permutations: 999 };
  const { seconds, result } = await timeIt(() => evaluate(test, feats, bundleAccess(bundle), opts));
  const t = result.timings;
  return [
    {
      id: quick ? 'evaluation.subject.quick.seconds' : 'evaluation.subject.seconds',
      label: `Objective evaluation of ${nTest} test episodes (${(frames / 125).toFixed(0)} s of motion), ${opts.seeds.length} seed(s)`,
      value: seconds,
      unit: 's',
      better: 'lower',
      note:
        `bundle: ${source}; synthesis ${(t.synthesis ?? 0).toFixed(1)} s, PT analysis ${((t.ptAnalysis ?? 0) + (t.realAnalysis ?? 0)).toFixed(1)} s, ` +
        `motion metrics ${(t.motionStats ?? 0).toFixed(1)} s, stream dependency ${(t.dependency ?? 0).toFixed(1)} s`,
    },
  ];
};
export default bench;

/**
 * `npm run train:planner -- --corpus data/corpus --out models/planner.json [--subjects s1,s2,s3] [--levels 3]`
 * Trains the laugh planner (src/planner/train-planner.ts) on a corpus's TextGrids and audio features
 * and writes the model file (src/planner/planner-model.ts), validated before it is written.
 */
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { parseArgs } from 'node:util';
import { readPlannerCorpus } from '../planner/node/planner-corpus.ts';
import type { PhoneSegment } from '../core/types.ts';
import { parsePlannerModel, serializePlannerModel } from '../planner/planner-model.ts';
import { trainPlanner } from '../planner/train-planner.ts';
import { parseAvlcSequences } from '../transcription/avlc.ts';

const USAGE =
  'usage: npm run train:planner -- --corpus DIR --out models/planner.json [--subjects s1,s2,s3] [--levels 3]\n' +
  '         [--real ../shared/real-laughs/avlc-sequences.json | none] [--real-share 0.5]';
const DEFAULT_REAL = '../shared/real-laughs/avlc-sequences.json';
/** The real laughs' share of every level's phone-chain counts (train-planner.ts; src/planner/README.md). */
const DEFAULT_REAL_SHARE = 0.5;

async function main(): Promise<void> {
  const { values } = parseArgs({
    options: {
      corpus: { type: 'string' },
      out: { type: 'string' },
      subjects: { type: 'string' },
      levels: { type: 'string' },
      real: { type: 'string', default: DEFAULT_REAL },
      'real-share': { type: 'string' },
      help: { type: 'boolean', short: 'h' },
    },
  });
  if (values.help) {
    console.log(USAGE);
    return;
  }
  if (!values.corpus || !values.out) {
    console.error(`train:planner: --corpus and --out are required\n${USAGE}`);
    process.exit(2);
  }
  const levels = values.levels === undefined ? 3 : Number(values.levels);
  if (!Number.isInteger(levels) || levels < 1 || levels > 16) {
    console.error(
      `train:planner: --levels must be an integer from 1 to 16, got "${values.levels}"\n${USAGE}`,
    );
    process.exit(2);
  }
  const share = values['real-share'] === undefined ? DEFAULT_REAL_SHARE : Number(values['real-share']);
  if (!(share >= 0 && share < 1)) {
    console.error(`train:planner: --real-share must be in [0, 1), got "${values['real-share']}"\n${USAGE}`);
    process.exit(2);
  }
  let real: { sequences: PhoneSegment[][]; share: number; source: string } | undefined;
  if (values.real !== 'none' && share > 0) {
    if (!existsSync(values.real)) {
      if (values.real !== DEFAULT_REAL) throw new Error(`${values.real}: no such file`);
      console.warn(`train:planner: ${values.real} not found; the phone chain is the corpus's alone`);
    } else
      real = {
        sequences: parseAvlcSequences(readFileSync(values.real, 'utf8'), values.real).map((l) => l.phones),
        share,
        source: path.normalize(values.real),
      };
  }
  const subjects = values.subjects?.split(',').filter(Boolean);
  const t0 = performance.now();
  const episodes = await readPlannerCorpus(values.corpus, subjects);
  const model = trainPlanner(episodes, { levels, source: path.normalize(values.corpus), real });
  const text = serializePlannerModel(model);
  parsePlannerModel(text, values.out);
  mkdirSync(path.dirname(values.out), { recursive: true });
  writeFileSync(values.out, text);
  const states = model.states
    .map((s) => `${s.label}${s.pause ? '(pause)' : ''}/${s.durationClass}`)
    .join(' ');
  console.log(
    `train:planner: ${episodes.length} episodes (${model.training.subjects.join(',')}), ${model.training.phones} phones, ` +
      `${model.states.length} states [${states}], pause >= ${model.pauseThresholdS.toFixed(3)} s, ` +
      `${model.levels} levels${real ? `, ${model.training.real?.laughs} real laughs (${model.training.real?.transitions} transitions) at share ${share} of the chain` : ''} -> ${values.out} (${(text.length / 1024).toFixed(1)} KiB, ${((performance.now() - t0) / 1000).toFixed(1)} s)`,
  );
}

main().catch((e) => {
  console.error(`train:planner: ${(e as Error).message}`);
  process.exit(1);
});

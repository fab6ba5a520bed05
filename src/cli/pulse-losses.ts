/**
 * `npm run report:pulse-losses -- --corpus DIR --subject ID --bundle FILE.json [--streams LIST] [--model K]
 * [--seed N]`: where a carried bundle loses the motion's bands (src/evaluation/pulse-losses.ts): the real
 * shake, its Viterbi reconstruction by the bundle's chains (plain and smoothed), and a synthesis's sampled
 * state means (plain and smoothed), power per band relative to the real shake's.
 */
import { readFile } from 'node:fs/promises';
import { FormatError } from '../core/errors.ts';
import { STREAMS } from '../core/streams.ts';
import { readCorpus } from '../corpus/node/corpus-reader.ts';
import { MOTION_BANDS } from '../evaluation/laugh-metrics.ts';
import { PULSE_LOSS_ROWS, type PulseLossRow, pulseLosses } from '../evaluation/pulse-losses.ts';
import { modelKindIds } from '../models/kinds/index.ts';
import { parseBundle } from '../models/bundle.ts';
import { FeatureCache } from '../models/node/feature-cache.ts';
import { intOption, parseCli, type UsageError, usageError } from './cli-args.ts';

const USAGE = `usage: npm run report:pulse-losses -- --corpus DIR --subject ID --bundle FILE.json [options]
  --streams LIST  stream names (default head_pitch,torso_pitch)
  --model K       the model kind whose synthesis is sampled (default ctplhmm)
  --seed N        synthesis seed (default 1)`;

const fail: UsageError = usageError('pulse-losses', USAGE);

const LABELS: Record<PulseLossRow, string> = {
  real: 'real shake (deg^2)',
  viterbi: 'Viterbi state means',
  viterbiSmooth: 'Viterbi, smooth curve',
  sampled: 'sampled state means',
  sampledSmooth: 'sampled, smooth curve',
};

async function main(): Promise<void> {
  const { values: v } = parseCli(fail, {
    options: {
      corpus: { type: 'string' },
      subject: { type: 'string' },
      bundle: { type: 'string' },
      streams: { type: 'string' },
      model: { type: 'string' },
      seed: { type: 'string' },
    },
  });
  const dir = v.corpus;
  const subject = v.subject;
  const bundlePath = v.bundle;
  if (!dir || !subject || !bundlePath) fail('--corpus, --subject and --bundle are required');
  const names = (v.streams ?? 'head_pitch,torso_pitch').split(',').map((s) => s.trim());
  const streams = names.map((n) => {
    const i = (STREAMS as readonly string[]).indexOf(n);
    if (i < 0) fail(`--streams: "${n}" is not one of ${STREAMS.join(', ')}`);
    return i;
  });
  const model = v.model ?? 'ctplhmm';
  if (!modelKindIds().includes(model as never))
    fail(`--model: "${model}" is not one of ${modelKindIds().join(', ')}`);
  const seed = intOption(fail, 'seed', v.seed, 0) ?? 1;

  const text = await readFile(bundlePath, 'utf8').catch(() => {
    throw new FormatError(bundlePath, 'file', 'a readable bundle JSON file', 'no such file');
  });
  const bundle = parseBundle(text, bundlePath);
  const corpus = await readCorpus(dir, { subjects: [subject] });
  if (corpus.episodes.length === 0)
    throw new FormatError(dir, `subject ${subject}`, 'at least one episode', 'none');
  const cache = new FeatureCache();
  const features = corpus.episodes.map((ep) => cache.features(ep));
  const meta = corpus.meta as { simulated?: boolean; seed?: number } | null;
  const label = meta?.simulated ? `SIMULATED corpus ${dir} (seed ${meta.seed ?? '?'})` : `corpus ${dir}`;
  const out = pulseLosses(bundle, corpus.episodes, features, streams, { model, seed });
  const pad = (s: string, n: number) => s.padEnd(n);
  console.log(
    `Pulse losses, ${label}, subject ${subject} (${corpus.episodes.length} episodes), bundle ${bundlePath}, ${model} seed ${seed}`,
  );
  console.log('power per band relative to the real shake (the stream minus the bundle posture split)');
  for (const s of out) {
    console.log(
      `\n${STREAMS[s.stream]}  ${MOTION_BANDS.map(([lo, hi]) => pad(`${lo}-${hi} Hz`, 11)).join('')}`,
    );
    for (const row of PULSE_LOSS_ROWS) {
      const cells =
        row === 'real' ? s.realPower.map((x) => x.toFixed(3)) : s.ratio[row].map((x) => x.toFixed(2));
      console.log(`  ${pad(LABELS[row], 24)}${cells.map((c) => pad(c, 11)).join('')}`);
    }
    console.log(
      `  state changes/s: Viterbi ${s.changesPerSecond.viterbi.toFixed(1)}, sampled ${s.changesPerSecond.sampled.toFixed(1)}; ` +
        `Viterbi residual / real sum of squares ${s.viterbiResidual.toFixed(2)}`,
    );
  }
}

main().catch((e) => {
  console.error(`pulse-losses: ${e instanceof FormatError ? e.message : ((e as Error).stack ?? e)}`);
  process.exit(1);
});

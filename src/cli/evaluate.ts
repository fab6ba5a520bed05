/**
 * `npm run evaluate -- --corpus <dir> --test-subject <id>[,<id>...] --bundle models/default.json [--seeds 3] [--out reports/]`
 * Objective evaluation (paper section 4.1 and beyond): prints the tables, writes <out>/evaluation.json
 * (every number + bundle provenance + corpus seed), <out>/evaluation.svg and .png.
 * Quick check while developing the models: `--motion-only --episodes 20 --seeds 1`.
 */
import { mkdir, readFile, writeFile } from 'node:fs/promises';
import path from 'node:path';
import { extractFeatures } from '../analysis/features.ts';
import { FormatError } from '../core/errors.ts';
import type { Episode } from '../core/types.ts';
import { readCorpus, readSubjects } from '../corpus/node/corpus-reader.ts';
import { bundleAccess, bundleSummary, type ExtraSynthesisOptions } from '../evaluation/bundle-access.ts';
import {
  DEFAULT_OPTIONS,
  evaluate,
  MODELS,
  type ModelName,
  type OutputMode,
} from '../evaluation/evaluate.ts';
import type { PtRule } from '../evaluation/periodicity-transform.ts';
import { evaluationFigureSpec } from '../evaluation/report-figure.ts';
import { formatReport } from '../evaluation/report-text.ts';
import type { ShortPolicy } from '../evaluation/table1.ts';
import { type Bundle, parseBundle } from '../models/bundle.ts';
import { svgToPng, vegaLiteToSvg } from '../report/node/plot.ts';
import { parseCli, type UsageError, usageError } from './cli-args.ts';

const USAGE = `usage: npm run evaluate -- --corpus DIR --test-subject ID[,ID...] --bundle FILE.json [options]
  --seeds N | a,b,c     number of synthesis seeds (1..N) or an explicit list (default 3)
  --out DIR             output folder (default reports/)
  --outputs LIST        synthesis output modes, first = primary (default means,smooth; the paper's is means)
  --pt-rules LIST       fractional,integer,mbest (default all three; first = primary)
  --models LIST         lhmm,tplhmm,ctplhmm (default all)
  --window-policy P     context (default) | skip: phone realizations shorter than --min-window
  --min-window S        seconds (default 1)
  --permutations N      circular-shift permutations for the dependency test (default 999)
  --quick               fewer permutations (199), rules fractional,integer, output means only
  --motion-only         skip Table 1 and the stream dependency: motion metrics, laugh figures, verdict only
  --episodes N          only the first N test episodes (natural order of their names)
  --verdict-models LIST the models the done-when targets apply to (default ctplhmm)
  --synthesis-options J JSON object passed to synthesize() with every call, e.g. '{"expressiveness":1.5}'
                        (model, seed and output are set by the evaluation)
  --baselines FROM      whose real motion sets the still pose and the oscillator's frequency and amplitude:
                        training (the bundle's training subjects, read from this corpus: what the models
                        know) | test (the test subject's own statistics: oracle baselines). Default:
                        training when this corpus is the bundle's training corpus, else test`;

const fail: UsageError = usageError('evaluate', `\n${USAGE}`);

function list<T extends string>(
  name: string,
  v: string | undefined,
  allowed: readonly T[],
  dflt: readonly T[],
): T[] {
  if (v === undefined) return [...dflt];
  const items = v
    .split(',')
    .map((s) => s.trim())
    .filter(Boolean);
  for (const it of items)
    if (!allowed.includes(it as T)) fail(`--${name}: "${it}" is not one of ${allowed.join(', ')}`);
  if (!items.length) fail(`--${name} is empty`);
  return items as T[];
}

async function main(): Promise<void> {
  const args = parseCli(fail, {
    options: {
      corpus: { type: 'string' },
      'test-subject': { type: 'string' },
      bundle: { type: 'string' },
      seeds: { type: 'string' },
      out: { type: 'string' },
      outputs: { type: 'string' },
      'pt-rules': { type: 'string' },
      models: { type: 'string' },
      'window-policy': { type: 'string' },
      'min-window': { type: 'string' },
      permutations: { type: 'string' },
      quick: { type: 'boolean' },
      'motion-only': { type: 'boolean' },
      episodes: { type: 'string' },
      'verdict-models': { type: 'string' },
      'synthesis-options': { type: 'string' },
      baselines: { type: 'string' },
      help: { type: 'boolean' },
    },
  }).values;
  if (args.help) {
    process.stdout.write(`${USAGE}\n`);
    return;
  }
  const corpusDir = args.corpus as string | undefined;
  const subject = args['test-subject'] as string | undefined;
  const bundlePath = args.bundle as string | undefined;
  if (!corpusDir) fail('--corpus is required');
  if (!subject) fail('--test-subject is required');
  // Several subjects are pooled (e.g. the training subjects, to see what a model makes in-sample).
  const subjects = [...new Set(subject.split(',').map((x) => x.trim()))].filter(Boolean);
  if (subjects.length === 0) fail('--test-subject: no subject id given');
  if (!bundlePath) fail('--bundle is required');
  const quick = Boolean(args.quick);
  const seedsArg = (args.seeds as string | undefined) ?? '3';
  const seeds = seedsArg.includes(',')
    ? seedsArg.split(',').map((s) => Number(s))
    : Array.from({ length: Number(seedsArg) }, (_, i) => i + 1);
  if (!seeds.length || seeds.some((s) => !Number.isInteger(s) || s < 0))
    fail(`--seeds: bad value "${seedsArg}"`);
  const outputs = list<OutputMode>(
    'outputs',
    args.outputs as string | undefined,
    ['means', 'smooth'],
    quick ? ['means'] : DEFAULT_OPTIONS.outputs,
  );
  const ptRules = list<PtRule>(
    'pt-rules',
    args['pt-rules'] as string | undefined,
    ['fractional', 'integer', 'mbest'],
    quick ? ['fractional', 'integer'] : DEFAULT_OPTIONS.ptRules,
  );
  const models = list<ModelName>('models', args.models as string | undefined, MODELS, MODELS);
  const policy = ((args['window-policy'] as string | undefined) ?? 'context') as ShortPolicy;
  if (policy !== 'context' && policy !== 'skip') fail(`--window-policy must be context or skip`);
  const minSeconds = Number((args['min-window'] as string | undefined) ?? '1');
  if (!(minSeconds > 0)) fail('--min-window must be a positive number of seconds');
  const permutations = Number((args.permutations as string | undefined) ?? (quick ? '199' : '999'));
  if (!Number.isInteger(permutations) || permutations < 0)
    fail('--permutations must be a non-negative integer');
  const outDir = (args.out as string | undefined) ?? 'reports';
  const motionOnly = Boolean(args['motion-only']);
  const episodesArg = args.episodes as string | undefined;
  const maxEpisodes = episodesArg === undefined ? Number.POSITIVE_INFINITY : Number(episodesArg);
  if (!(Number.isInteger(maxEpisodes) && maxEpisodes >= 1) && episodesArg !== undefined)
    fail(`--episodes must be a positive integer, got "${episodesArg}"`);
  const verdictModels = list<ModelName>(
    'verdict-models',
    args['verdict-models'] as string | undefined,
    MODELS,
    DEFAULT_OPTIONS.verdictModels,
  );
  for (const m of verdictModels)
    if (!models.includes(m)) fail(`--verdict-models: ${m} is not among the evaluated --models`);
  let synthesisOptions: ExtraSynthesisOptions = {};
  const synthArg = args['synthesis-options'] as string | undefined;
  if (synthArg !== undefined) {
    try {
      synthesisOptions = JSON.parse(synthArg);
    } catch (e) {
      fail(`--synthesis-options: not JSON (${(e as Error).message})`);
    }
    if (typeof synthesisOptions !== 'object' || synthesisOptions === null || Array.isArray(synthesisOptions))
      fail('--synthesis-options must be a JSON object');
    for (const k of ['model', 'seed', 'output'])
      if (k in synthesisOptions) fail(`--synthesis-options: "${k}" is set by the evaluation`);
  }

  const baselines = args.baselines as string | undefined;
  if (baselines !== undefined && baselines !== 'training' && baselines !== 'test')
    fail(`--baselines: "${baselines}" is not one of training, test`);

  const t0 = performance.now();
  // The corpus first: a missing file is reported before anything is computed.
  process.stderr.write(`reading ${corpusDir} subject ${subject} ...\n`);
  const corpus = await readCorpus(corpusDir, { subjects });
  const bundleText = await readFile(bundlePath, 'utf8').catch(() => {
    throw new FormatError(bundlePath, 'file', 'a readable bundle JSON file', 'no such file');
  });
  // A missing record is said too: figures from a bundle of unknown analysis settings are worth a note.
  const bundle = parseBundle(bundleText, bundlePath, {
    onWarning: (m, c) => process.stderr.write(`${c.status === 'differs' ? 'warning' : 'note'}: ${m}\n`),
  });
  if (corpus.episodes.length === 0)
    throw new FormatError(corpusDir, `subject ${subject}`, 'at least one episode', 'none');
  const totalEpisodes = corpus.episodes.length;
  const wholeSubjects = corpus.episodes;
  corpus.episodes = corpus.episodes.slice(0, maxEpisodes);
  for (const s of subjects)
    if (bundle.provenance.trainingSubjects.includes(s))
      process.stderr.write(`WARNING: test subject ${s} is one of the bundle's training subjects\n`);
  process.stderr.write(`extracting audio features of ${corpus.episodes.length} episodes ...\n`);
  const features = corpus.episodes.map((ep) => extractFeatures(ep.audio, { fps: ep.motion.fps }));
  const baselineFrom = await baselineEpisodes(baselines, corpusDir, bundle.provenance, wholeSubjects);
  const readSeconds = (performance.now() - t0) / 1000;
  const meta = (corpus.meta ?? null) as {
    simulated?: boolean;
    seed?: number;
    generator?: { name?: string; version?: string };
  } | null;
  const simulated = meta?.simulated === true;
  const subset =
    corpus.episodes.length < totalEpisodes
      ? `, first ${corpus.episodes.length} of ${totalEpisodes} episodes of ${subject}`
      : '';
  const label = simulated
    ? `measured on the simulated corpus (seed ${meta?.seed ?? '?'}${subset})`
    : `measured on corpus ${path.basename(path.resolve(corpusDir))}${subset}`;

  const result = evaluate(corpus.episodes, features, bundleAccess(bundle, synthesisOptions), {
    seeds,
    models,
    outputs,
    ptRules,
    window: { policy, minSeconds },
    permutations,
    motionOnly,
    verdictModels,
    baselineFrom,
    onProgress: (m) => process.stderr.write(`  ${m}\n`),
  });
  result.timings.readCorpusAndFeatures = readSeconds;
  process.stdout.write(`${formatReport(result, label)}\n`);

  await mkdir(outDir, { recursive: true });
  const json = {
    label,
    corpus: {
      path: path.resolve(corpusDir),
      simulated,
      seed: meta?.seed ?? null,
      generator: meta?.generator ?? null,
      testSubject: subject,
      episodesEvaluated: corpus.episodes.length,
      episodesOfSubject: totalEpisodes,
      warnings: corpus.warnings.length,
    },
    synthesisOptions,
    bundle: {
      path: path.resolve(bundlePath),
      provenance: bundle.provenance,
      summary: bundleSummary(bundle),
      extractor: bundle.features.extractor,
    },
    featureExtractor: 'src/analysis/features.ts extractFeatures',
    ptRuleNote:
      'fractional = bias-corrected score ||pi_T x||^2/||x||^2 - bins/N over real-valued periods T (folded projection); ' +
      'integer = the same over integer p (algorithms.md 4.4); mbest = faithful mbest(x, 5, N/3), strongest entry. ' +
      'The first rule listed in settings.ptRules is the primary one.',
    ...result,
  };
  const jsonPath = path.join(outDir, 'evaluation.json');
  await writeFile(
    jsonPath,
    JSON.stringify(json, (_k, v) => (typeof v === 'number' && !Number.isFinite(v) ? null : v), 1),
  );
  const svg = await vegaLiteToSvg(evaluationFigureSpec(result, { label }));
  await writeFile(path.join(outDir, 'evaluation.svg'), svg);
  await writeFile(path.join(outDir, 'evaluation.png'), svgToPng(svg));
  process.stdout.write(
    `\nwrote ${jsonPath}, ${path.join(outDir, 'evaluation.svg')}, ${path.join(outDir, 'evaluation.png')}\n`,
  );
}

/**
 * The baselines' source episodes: the bundle's training subjects when this corpus is the folder the
 * bundle was trained on (its provenance), else none (the test episodes: oracle statistics).
 */
async function baselineEpisodes(
  choice: 'training' | 'test' | undefined,
  corpusDir: string,
  provenance: Bundle['provenance'],
  read: readonly Episode[],
): Promise<{ label: string; episodes: Episode[] } | undefined> {
  if (choice === 'test') return undefined;
  const trained = provenance.corpus;
  const sameFolder = trained.path !== null && path.resolve(trained.path) === path.resolve(corpusDir);
  const subjects = provenance.trainingSubjects;
  const why = !sameFolder
    ? `the bundle was trained on ${trained.path ?? 'an unrecorded corpus'}, not on ${corpusDir}`
    : subjects.length === 0
      ? 'the bundle names no training subjects'
      : '';
  if (why) {
    if (choice === 'training') fail(`--baselines training: ${why}`);
    process.stderr.write(`note: baselines from the test episodes (oracle statistics): ${why}\n`);
    return undefined;
  }
  const episodes = await readSubjects(corpusDir, subjects, read, {
    onReading: (missing) =>
      process.stderr.write(`reading the training subjects ${missing.join(',')} for the baselines ...\n`),
  });
  if (episodes.length === 0)
    throw new FormatError(
      corpusDir,
      `subjects ${subjects.join(',')}`,
      "the bundle's training episodes",
      'none',
    );
  return { label: `the training subjects ${subjects.join(', ')} (what the models know)`, episodes };
}

main().catch((e) => {
  if (e instanceof FormatError) {
    process.stderr.write(`error: ${e.message}\n`);
    process.exit(1);
  }
  process.stderr.write(`${(e as Error).stack ?? e}\n`);
  process.exit(1);
});

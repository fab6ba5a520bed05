/**
 * `npm run train -- --corpus <dir> --train-subjects s1,s2 --out models/<name>.json [--seed N] [--quick]
 *                   [--eval-subjects s3] [--workers N] [--ais-levels N] [--no-coupled]`
 * Trains the 23 Animation Generators x {LHMM, TPLHMM, CTPLHMM} (paper section 3) and writes a bundle.
 * Audio features come from src/analysis/features.ts (cached per episode in data/cache/features/<hash of
 * src/analysis>), generators train in worker threads, and every EM iteration's log-likelihood goes to
 * reports/train/<name>.log.jsonl. Held-out subjects (default: the corpus subjects not trained on) are
 * scored with the final, rounded bundle.
 */
import { execSync } from 'node:child_process';
import { mkdirSync, writeFileSync } from 'node:fs';
import { cpus, loadavg } from 'node:os';
import path from 'node:path';
import { parseArgs } from 'node:util';
import { gzipSync } from 'node:zlib';
import cliProgress from 'cli-progress';
import { readCorpus } from '../corpus/node/corpus-reader.ts';
import { FormatError } from '../core/errors.ts';
import type { GeneratorKey } from '../core/phonemes.ts';
import {
  type Bundle,
  type GeneratorEntry,
  type ModelLogLik,
  resolveGenerator,
  serializeBundle,
  validateBundle,
} from '../models/bundle.ts';
import { WorkerPool } from '../models/node/worker-pool.ts';
import { AIS_LEVELS } from '../models/evaluate-generators.ts';
import type { WorkerTask } from '../models/node/train-worker.ts';
import { assembleBundle, prepareSegments } from '../models/train-bundle.ts';
import {
  assembleGenerators,
  decideFallbacks,
  groupSegments,
  type LogEvent,
  segmentStats,
  type TrainedModels,
  type TrainOptions,
  choicesNote,
} from '../models/train-generators.ts';
import { cutEpisode, type TrainingSegment } from '../models/training-data.ts';
import {
  ALL_TEMPLATES,
  LADDER_TEMPLATES,
  RING_TEMPLATES,
  templateByName,
} from '../models/emission-templates.ts';
import { SHAKE_TEMPLATES, SWAY_TEMPLATES } from '../models/train-carried.ts';
import {
  type CarriedRun,
  type CarriedRunOptions,
  corpusMeta,
  featuresFor,
  MissingSubjectError,
  trainCarriedCorpus,
} from '../models/node/train-pipeline.ts';
import { FPS, N_STREAMS } from '../core/streams.ts';

const USAGE = `usage: npm run train -- --corpus DIR --train-subjects s1,s2 --out models/NAME.json
                        [--seed N] [--quick] [--eval-subjects s3] [--workers N] [--ais-levels N] [--no-coupled]
                        [--chain carried|restart] [--no-phone-lag] [--shake-templates a,b]
                        [--posture-low-pass HZ] [--sway-templates a,b] [--no-sway-calibration]
  --chain           carried (default): the generators of a stream share one chain, trained over whole
                    episodes, the state carried across phones (src/models/switching-chains.ts);
                    restart: the paper's independent per-phone training and synthesis
  --corpus          corpus folder (src/corpus/node/corpus-reader.ts layout)
  --train-subjects  comma-separated subject folders to train on
  --out             bundle path (JSON)
  --seed            training seed (default 1)
  --quick           fewer templates and iterations (a smoke run)
  --eval-subjects   held-out subjects to score (default: the others in the corpus; "none" to skip)
  --workers         worker threads (default: number of cores, at most 4)
  --ais-levels      annealing levels of the CTPLHMM likelihood (AIS, default 50; 0 = skip)
  --no-coupled      do not train the CTPLHMM
  --no-phone-lag    carried: switch generators at the phone boundaries themselves, not as late as the
                    body answers the audio (features.phoneLagFrames, models/README.md)
  --shake-templates carried: the emission templates tried for the shake chains, the best training
                    likelihood kept per stream (default ${SHAKE_TEMPLATES.join(',')}; also ${RING_TEMPLATES.map((t) => t.name).join(',')}:
                    two loops, full and half amplitude, models/README.md)
  --sway-templates  carried: the templates tried for the sway (posture band) chains (default
                    ${SWAY_TEMPLATES.join(',')}; also ${LADDER_TEMPLATES.map((t) => t.name).join(',')}: levels that move up and down, models/README.md)
  --posture-low-pass carried: split posture from shake with a zero-phase Butterworth low-pass at HZ
                    (e.g. 2.2) instead of the 0.8 s moving averages (src/models/posture.ts, models/README.md)
  --no-sway-calibration carried: keep the sway chains' emissions as fitted, not scaled so that the
                    synthesized posture band is as large as the training subjects' (src/synthesis/sway-calibration.ts)`;

function fail(msg: string): never {
  console.error(`train: ${msg}\n${USAGE}`);
  process.exit(2);
}

function intArg(name: string, v: string | undefined, min: number, dflt: number): number {
  if (v === undefined) return dflt;
  const n = Number(v);
  if (!Number.isInteger(n) || n < min) fail(`--${name} must be an integer >= ${min}, got "${v}"`);
  return n;
}

function gitCommit(): string | null {
  try {
    return execSync('git rev-parse HEAD', { stdio: ['ignore', 'pipe', 'ignore'] })
      .toString()
      .trim();
  } catch {
    return null;
  }
}

interface Progress {
  increment(n: number, payload: { stage: string; key: string }): void;
  stop(): void;
}

/** cli-progress bars on a terminal; plain lines (every 10 %) when the output is a file or a pipe. */
class Bars {
  private readonly multi = process.stdout.isTTY
    ? new cliProgress.MultiBar(
        { format: ' {bar} {value}/{total} | {stage} {key}', hideCursor: true, clearOnComplete: false },
        cliProgress.Presets.shades_classic,
      )
    : null;

  create(total: number, stage: string): Progress {
    if (this.multi) return this.multi.create(total, 0, { stage, key: '' });
    let done = 0;
    let shown = -1;
    return {
      increment: (n, p) => {
        done += n;
        const decile = Math.floor((10 * done) / Math.max(total, 1));
        if (decile !== shown) {
          shown = decile;
          console.log(`  [${done}/${total}] ${p.stage} ${p.key}`);
        }
      },
      stop: () => {},
    };
  }

  log(text: string): void {
    if (this.multi) this.multi.log(text);
    else process.stdout.write(text);
  }

  stop(): void {
    this.multi?.stop();
  }
}

const perFrame = (ll: ModelLogLik | null, k: 'lhmm' | 'tplhmm' | 'ctplhmm') =>
  ll && ll[k] !== null && ll.frames > 0 ? ((ll[k] as number) / ll.frames).toFixed(4) : '-';

async function main() {
  let values: Record<string, string | boolean | undefined>;
  try {
    values = parseArgs({
      options: {
        corpus: { type: 'string' },
        'train-subjects': { type: 'string' },
        out: { type: 'string' },
        seed: { type: 'string' },
        quick: { type: 'boolean' },
        'eval-subjects': { type: 'string' },
        workers: { type: 'string' },
        'ais-levels': { type: 'string' },
        'no-coupled': { type: 'boolean' },
        'no-phone-lag': { type: 'boolean' },
        'no-sway-calibration': { type: 'boolean' },
        'shake-templates': { type: 'string' },
        'posture-low-pass': { type: 'string' },
        'sway-templates': { type: 'string' },
        chain: { type: 'string' },
        help: { type: 'boolean' },
      },
    }).values;
  } catch (e) {
    fail((e as Error).message);
  }
  if (values.help) {
    console.log(USAGE);
    return;
  }
  const corpusDir = values.corpus as string | undefined;
  const out = values.out as string | undefined;
  if (!corpusDir) fail('--corpus is required');
  if (!out) fail('--out is required');
  if (!values['train-subjects']) fail('--train-subjects is required');
  const trainSubjects = String(values['train-subjects'])
    .split(',')
    .map((s) => s.trim())
    .filter(Boolean);
  const seed = intArg('seed', values.seed as string | undefined, 0, 1);
  const quick = values.quick === true;
  const workers = intArg('workers', values.workers as string | undefined, 1, Math.min(4, cpus().length));
  const aisLevels = intArg('ais-levels', values['ais-levels'] as string | undefined, 0, AIS_LEVELS);
  const skipCoupled = values['no-coupled'] === true;
  const templateList = (flag: string): string[] | undefined => {
    const arg = values[flag] as string | undefined;
    const names = arg
      ?.split(',')
      .map((x) => x.trim())
      .filter(Boolean);
    if (names && names.length === 0) fail(`--${flag}: no template name given`);
    for (const n of names ?? [])
      if (!templateByName(n))
        fail(
          `--${flag}: unknown template "${n}" (known: ${ALL_TEMPLATES.map((t) => t.name).join(', ')}; ` +
            'or a pattern sine{N}x{M}, sine{N}x{M}a{fraction}, ring{n}x{M}, ladder{n})',
        );
    return names;
  };
  const shakeTemplates = templateList('shake-templates');
  const swayTemplates = templateList('sway-templates');
  const lowPassArg = values['posture-low-pass'] as string | undefined;
  const postureLowPassHz = lowPassArg === undefined ? undefined : Number(lowPassArg);
  if (postureLowPassHz !== undefined && !(postureLowPassHz >= 0 && postureLowPassHz < FPS / 2))
    fail(`--posture-low-pass: a cutoff in [0, ${FPS / 2}) Hz, got "${lowPassArg}"`);
  const chain = (values.chain as string | undefined) ?? 'carried';
  if (chain !== 'carried' && chain !== 'restart') fail(`--chain must be carried or restart, got "${chain}"`);
  const t0 = performance.now();
  const evalArg = values['eval-subjects'] as string | undefined;
  const evalList = evalArg === 'none' ? [] : evalArg ? evalArg.split(',').map((s) => s.trim()) : undefined;
  if (chain === 'carried') {
    await trainCarried(out, {
      corpusDir,
      trainSubjects,
      evalSubjects: evalList,
      seed,
      quick,
      skipCoupled,
      phoneLag: values['no-phone-lag'] !== true,
      swayCalibration: values['no-sway-calibration'] !== true,
      shakeTemplates,
      swayTemplates,
      postureLowPassHz,
      workers,
      gitCommit: gitCommit(),
    });
    return;
  }

  const corpus = await readCorpus(corpusDir);
  const present = [...new Set(corpus.episodes.map((e) => e.subject))];
  for (const s of trainSubjects)
    if (!present.includes(s)) fail(`subject "${s}" not found in ${corpusDir} (has ${present.join(', ')})`);
  const evalSubjects = evalList ?? present.filter((s) => !trainSubjects.includes(s));
  const trainEps = corpus.episodes.filter((e) => trainSubjects.includes(e.subject));
  const evalEps = corpus.episodes.filter((e) => evalSubjects.includes(e.subject));
  const meta = corpusMeta(corpus.meta);
  console.log(
    `train: corpus ${corpusDir} (${meta.name ?? 'no corpus.json name'}, seed ${meta.seed ?? '-'}): ${trainEps.length} training episodes (${trainSubjects.join(',')}), ${evalEps.length} held-out (${evalSubjects.join(',') || 'none'}); ${workers} workers${quick ? ', QUICK' : ''}`,
  );

  const pool = new WorkerPool(new URL('../models/node/train-worker.ts', import.meta.url), workers);
  const bars = new Bars();
  try {
    const fb = bars.create(trainEps.length + evalEps.length, 'features');
    const feats = await featuresFor([...trainEps, ...evalEps], pool, (ep, cached) =>
      fb.increment(1, { stage: cached ? 'features (cached)' : 'features', key: `${ep.subject}/${ep.id}` }),
    );
    fb.stop();
    const trainFeats = feats.slice(0, trainEps.length);
    const evalFeats = feats.slice(trainEps.length);
    const { norm, segments } = prepareSegments(trainEps, trainFeats);
    const heldSegments: TrainingSegment[] = evalEps.flatMap((ep, i) => cutEpisode(ep, evalFeats[i], norm));
    const by = groupSegments(segments);
    const stats = segmentStats(by);
    const { trained, fallbacks } = decideFallbacks(stats, 3, 250);
    for (const f of fallbacks) console.log(`  fallback ${f.key} -> ${f.to} (${f.reason})`);

    const name = path.basename(out).replace(/\.json$/, '');
    mkdirSync('reports/train', { recursive: true });
    const logFile = path.join('reports/train', `${name}.log.jsonl`);
    const logLines: string[] = [];
    const options: Omit<TrainOptions, 'onLog'> = { seed, quick, skipCoupled };
    const gb = bars.create(trained.length, 'training');
    // Largest generators first, so the pool finishes together.
    const order = [...trained].sort((a, b) => stats.get(b)!.frames - stats.get(a)!.frames);
    const results: Record<GeneratorKey, GeneratorEntry> = {};
    const choiceNotes = new Map<GeneratorKey, string>();
    const tTrain = performance.now();
    await Promise.all(
      order.map(async (key) => {
        const t = performance.now();
        const { choices, ...m } = await pool.run<TrainedModels>(
          { task: 'train', key, segments: by.get(key)!, options } satisfies WorkerTask,
          (e) => logLines.push(JSON.stringify(e as LogEvent)),
        );
        choiceNotes.set(key, choicesNote(key, choices));
        results[key] = { data: stats.get(key)!, fallback: null, ...m };
        gb.increment(1, { stage: 'trained', key });
        bars.log(
          `  ${key.padEnd(15)} ${String(stats.get(key)!.frames).padStart(6)} frames  LL/frame lhmm ${perFrame(m.logLik, 'lhmm')}  tplhmm ${perFrame(m.logLik, 'tplhmm')}  (${((performance.now() - t) / 1000).toFixed(1)} s)\n`,
        );
      }),
    );
    gb.stop();
    const trainSeconds = (performance.now() - tTrain) / 1000;
    writeFileSync(logFile, `${logLines.join('\n')}\n`);
    const generators = assembleGenerators(results, fallbacks, stats);
    let bundle: Bundle = assembleBundle(
      norm,
      generators,
      { seed, quick },
      {
        corpus: { ...meta, path: corpusDir },
        trainingSubjects: trainSubjects,
        gitCommit: gitCommit(),
        extractor: 'src/analysis/features.ts extractFeatures: Praat To Pitch (ac) + To Intensity at 125 fps',
        notes: [
          `training wall-clock ${trainSeconds.toFixed(1)} s on ${workers} worker(s)`,
          'logLik figures are summed over the 6 streams; ctplhmm by annealed importance sampling from the independent TPLHMMs',
          'duration-prior strength and TPLHMM slope ridge chosen per generator and stream on validation inside the training subjects (src/models/validation.ts, one-standard-error rule)',
          ...trained.map((k) => choiceNotes.get(k)!),
        ],
      },
      trainSeconds,
    );

    // Score the ROUNDED bundle on training and held-out segments (ctplhmm by AIS).
    const eb = bars.create(trained.length * 2, 'evaluating');
    const heldBy = groupSegments(heldSegments);
    const trainLL: Record<string, ModelLogLik> = {};
    const heldLL: Record<string, ModelLogLik> = {};
    await Promise.all(
      trained.flatMap((key) => [
        pool
          .run<ModelLogLik>({
            task: 'evaluate',
            entry: bundle.generators[key],
            segments: by.get(key)!,
            aisLevels,
            seed,
          } satisfies WorkerTask)
          .then((r) => {
            trainLL[key] = r;
            eb.increment(1, { stage: 'evaluated (train)', key });
          }),
        (async () => {
          // Held-out segments of every key that resolves to this trained generator.
          const keys = Object.keys(bundle.generators).filter((k) => resolveGenerator(bundle, k).key === key);
          const segs = keys.flatMap((k) => heldBy.get(k) ?? []);
          heldLL[key] = await pool.run<ModelLogLik>({
            task: 'evaluate',
            entry: bundle.generators[key],
            segments: segs,
            aisLevels,
            seed: seed + 1,
          } satisfies WorkerTask);
          eb.increment(1, { stage: 'evaluated (held-out)', key });
        })(),
      ]),
    );
    eb.stop();
    bars.stop();
    const sum = (rec: Record<string, ModelLogLik>) => {
      const tot = { lhmm: 0, tplhmm: 0, ctplhmm: 0 as number | null, frames: 0 };
      for (const r of Object.values(rec)) {
        tot.lhmm += r.lhmm;
        tot.tplhmm += r.tplhmm;
        tot.ctplhmm =
          tot.ctplhmm === null || r.ctplhmm === null
            ? r.frames > 0
              ? null
              : tot.ctplhmm
            : tot.ctplhmm + r.ctplhmm;
        tot.frames += r.frames;
      }
      return tot;
    };
    const trainTot = sum(trainLL);
    const heldTot = sum(heldLL);
    for (const key of trained) bundle.generators[key].logLik = trainLL[key];
    bundle.provenance.finalLogLik = Object.fromEntries(
      Object.entries(bundle.generators).map(([k, g]) => [k, g.logLik]),
    );
    bundle.provenance.heldOut = evalSubjects.length
      ? {
          subjects: evalSubjects,
          frames: heldTot.frames,
          logLik: { lhmm: heldTot.lhmm, tplhmm: heldTot.tplhmm, ctplhmm: heldTot.ctplhmm },
        }
      : null;
    bundle.provenance.notes.push(
      `total time ${((performance.now() - t0) / 1000).toFixed(1)} s (features, training, evaluation)`,
    );
    const text = serializeBundle(bundle);
    bundle = validateBundle(JSON.parse(text), out);
    mkdirSync(path.dirname(out), { recursive: true });
    writeFileSync(out, text);
    const gz = gzipSync(text).length;
    const fmt = (t: typeof trainTot) =>
      `LL/frame lhmm ${(t.lhmm / t.frames).toFixed(4)}  tplhmm ${(t.tplhmm / t.frames).toFixed(4)}  ctplhmm ${t.ctplhmm === null ? '-' : (t.ctplhmm / t.frames).toFixed(4)}  (${t.frames} frames)`;
    console.log(`training  ${fmt(trainTot)}`);
    if (evalSubjects.length) console.log(`held-out  ${fmt(heldTot)}  [${evalSubjects.join(',')}]`);
    console.log(
      `training time ${trainSeconds.toFixed(1)} s; total ${((performance.now() - t0) / 1000).toFixed(1)} s`,
    );
    console.log(
      `wrote ${out}: ${(text.length / 1024).toFixed(1)} KiB, gzip ${(gz / 1024).toFixed(1)} KiB; log ${logFile}`,
    );
  } finally {
    bars.stop();
    await pool.close();
  }
}

/** The default path: the library's carried pipeline (node/train-pipeline.ts), then the file and a summary. */
async function trainCarried(out: string, o: CarriedRunOptions): Promise<void> {
  const bars = new Bars();
  let fb: Progress | null = null;
  const cb = bars.create(
    N_STREAMS * 2 + (o.skipCoupled ? 0 : 1) + (o.swayCalibration === false ? 0 : 1),
    'training (carried chains)',
  );
  let run: CarriedRun;
  try {
    run = await trainCarriedCorpus({
      ...o,
      onStart: (i) =>
        console.log(
          `train: corpus ${o.corpusDir}: ${i.trainEpisodes} training episodes (${o.trainSubjects.join(',')}), ${i.evalEpisodes} held-out (${i.evalSubjects.join(',') || 'none'}); ${o.workers} workers${o.quick ? ', QUICK' : ''}`,
        ),
      onFeatures: (ep, cached, total) => {
        fb ??= bars.create(total, 'features');
        fb.increment(1, { stage: cached ? 'features (cached)' : 'features', key: `${ep.subject}/${ep.id}` });
      },
      onProgress: (stage) => cb.increment(1, { stage, key: '' }),
    });
  } catch (e) {
    if (e instanceof MissingSubjectError) fail(e.message);
    throw e;
  } finally {
    bars.stop();
  }
  const { bundle, text, seconds } = run;
  mkdirSync(path.dirname(out), { recursive: true });
  writeFileSync(out, text);
  const tr = bundle.provenance.finalLogLik.episodes!;
  const per = (ll: number, n: number) => (ll / n).toFixed(4);
  console.log(
    `training  LL/frame lhmm ${per(tr.lhmm, tr.frames)}  tplhmm ${per(tr.tplhmm, tr.frames)}  (${tr.frames} frames)`,
  );
  const h = bundle.provenance.heldOut;
  if (h)
    console.log(
      `held-out  LL/frame lhmm ${per(h.logLik.lhmm!, h.frames)}  tplhmm ${per(h.logLik.tplhmm!, h.frames)}  (${h.frames} frames) [${h.subjects.join(',')}]`,
    );
  console.log(
    `wall ${seconds.total.toFixed(1)} s (corpus ${seconds.read.toFixed(1)}, features ${seconds.features.toFixed(1)}, training ${seconds.training.toFixed(1)}, held-out ${seconds.heldOut.toFixed(1)}); wrote ${out}: ${(text.length / 1024).toFixed(1)} KiB, gzip ${(gzipSync(text).length / 1024).toFixed(1)} KiB`,
  );
  const cpu = process.cpuUsage();
  console.log(
    `CPU ${((cpu.user + cpu.system) / 1e6).toFixed(1)} s (user ${(cpu.user / 1e6).toFixed(1)}, system ${(cpu.system / 1e6).toFixed(1)}, all threads); load average ${loadavg()
      .map((v) => v.toFixed(2))
      .join(' ')}`,
  );
}

main().catch((e) => {
  if (e instanceof FormatError) console.error(`train: ${e.message}`);
  else console.error(e);
  process.exit(1);
});

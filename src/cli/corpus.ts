/**
 * `npm run corpus -- [--out data/corpus] [--seed 1] [--style default] [--episodes N] [--subjects s1,s2,s3]
 *                    [--workers N] [--params overrides.json] [--plot [reports/corpus-episodes.png]]`
 * Generates the SIMULATED reference laughter corpus and prints its summary, including the measured
 * motion per subject (also `npm start`). --params is merged on top of the --style.
 */
import { readFileSync } from 'node:fs';
import { generateEpisode, planOf } from '../corpus/simulator/generate.ts';
import {
  GENERATOR_NAME,
  GENERATOR_VERSION,
  mergeParams,
  validateParams,
} from '../corpus/simulator/params.ts';
import { motionTable } from '../corpus/simulator/motion-stats.ts';
import { STYLES, styleParams } from '../corpus/simulator/styles.ts';
import { writeSimulatedCorpus } from '../corpus/simulator/node/write-corpus.ts';
import { episodesPlotSpec } from '../report/corpus-plot.ts';
import { writePlot } from '../report/node/plot.ts';
import { FPS } from '../core/streams.ts';
import { intOption, parseCli, type UsageError, usageError } from './cli-args.ts';

const USAGE = `usage: npm run corpus -- [--out DIR] [--seed N] [--style NAME] [--episodes N] [--subjects s1,s2,s3]
                         [--workers N] [--params FILE.json] [--plot [FILE.png]] [--quiet]
  --out       output folder (default data/corpus)
  --seed      random seed (default 1); same seed => byte-identical corpus
  --style     named parameter preset (default "default"):
${STYLES.map((s) => `              ${s.id}: ${s.description}`).join('\n')}
  --episodes  total episodes, split over subjects like the default 103/102/54 (default 259)
  --subjects  comma-separated subject ids (default all: s1,s2,s3)
  --workers   worker threads (default 2; 1 = no worker)
  --params    JSON file deep-merged into the style's parameters (see corpus.json "parameters")
  --plot      also plot one intense episode per subject (default reports/corpus-episodes.png)`;

const fail: UsageError = usageError('corpus', USAGE);
const intArg = (name: string, v: string | undefined, min: number) => intOption(fail, name, v, min);

async function main() {
  // --plot takes an optional path: accept a bare --plot by rewriting it.
  const argv = process.argv.slice(2);
  const pi = argv.indexOf('--plot');
  if (pi >= 0 && (pi === argv.length - 1 || argv[pi + 1].startsWith('--'))) argv[pi] = '--plot-default';
  const parsed = parseCli(fail, {
    args: argv,
    options: {
      out: { type: 'string' },
      seed: { type: 'string' },
      style: { type: 'string' },
      episodes: { type: 'string' },
      subjects: { type: 'string' },
      workers: { type: 'string' },
      params: { type: 'string' },
      plot: { type: 'string' },
      'plot-default': { type: 'boolean' },
      quiet: { type: 'boolean' },
      help: { type: 'boolean' },
    },
    strict: true,
    allowPositionals: false,
  });
  const v = parsed.values as Record<string, string | boolean | undefined>;
  if (v.help) {
    console.log(USAGE);
    return;
  }
  const out = (v.out as string | undefined) ?? 'data/corpus';
  const seed = intArg('seed', v.seed as string | undefined, 0) ?? 1;
  const totalEpisodes = intArg('episodes', v.episodes as string | undefined, 1);
  const workers = intArg('workers', v.workers as string | undefined, 1) ?? 2;
  const styleId = (v.style as string | undefined) ?? 'default';
  if (!STYLES.some((s) => s.id === styleId))
    fail(`unknown --style "${styleId}" (known: ${STYLES.map((s) => s.id).join(', ')})`);
  let params = styleParams(styleId, seed);
  if (typeof v.params === 'string') {
    let override: unknown;
    try {
      override = JSON.parse(readFileSync(v.params, 'utf8'));
    } catch (e) {
      fail(`cannot read --params ${v.params}: ${(e as Error).message}`);
    }
    params = mergeParams(params, override);
    params.seed = seed;
    try {
      validateParams(params, v.params);
    } catch (e) {
      fail((e as Error).message);
    }
  }
  const known = params.subjects.map((s) => s.id);
  const subjects = typeof v.subjects === 'string' ? v.subjects.split(',').filter(Boolean) : undefined;
  for (const s of subjects ?? [])
    if (!known.includes(s)) fail(`unknown subject "${s}" (known: ${known.join(', ')})`);

  console.log(
    `${GENERATOR_NAME} ${GENERATOR_VERSION}: generating a SIMULATED laughter corpus (style ${styleId}, seed ${seed}) into ${out}`,
  );
  const t0 = performance.now();
  let lastPrint = 0;
  const { meta, metaPath } = await writeSimulatedCorpus(params, out, {
    totalEpisodes,
    subjects,
    workers,
    onEpisode: (done, total) => {
      const now = performance.now();
      if (!v.quiet && process.stdout.isTTY && (now - lastPrint > 250 || done === total)) {
        lastPrint = now;
        process.stdout.write(`\r  ${done}/${total} episodes`);
        if (done === total) process.stdout.write('\n');
      }
    },
  });
  const seconds = (performance.now() - t0) / 1000;
  const s = meta.summary;
  console.log(
    `simulated corpus written in ${seconds.toFixed(1)} s (${workers} worker${workers > 1 ? 's' : ''}): ${metaPath}`,
  );
  console.log(
    `  ${s.episodes} episodes, ${s.frames} motion frames at ${FPS} fps, ${s.totalDurationS.toFixed(1)} s of audio at 44.1 kHz`,
  );
  console.log(
    `  episode duration (s): min ${s.durationS.min.toFixed(2)}, median ${s.durationS.median.toFixed(2)}, mean ${s.durationS.mean.toFixed(2)}, max ${s.durationS.max.toFixed(2)}`,
  );
  for (const [id, p] of Object.entries(s.perSubject)) {
    console.log(`  ${id}: ${p.episodes} episodes, ${p.frames} frames, ${p.durationS.toFixed(1)} s`);
  }
  const nPhones = Object.values(s.phoneCounts).reduce<number>(
    (a, c) => a + (typeof c === 'number' ? c : c.low + c.high),
    0,
  );
  console.log(`  phones (after merging runs): ${nPhones}`);
  const rows = Object.entries(s.phoneCounts)
    .map(([label, c]) => ({
      label,
      low: typeof c === 'number' ? c : c.low,
      high: typeof c === 'number' ? 0 : c.high,
      sil: typeof c === 'number',
    }))
    .sort((a, b) => b.low + b.high - (a.low + a.high));
  for (const r of rows) {
    const n = r.low + r.high;
    const share = ((100 * n) / Math.max(1, nPhones)).toFixed(1).padStart(5);
    console.log(
      `    ${r.label.padEnd(9)} ${String(n).padStart(6)} ${share}%${r.sil ? '' : `   low ${r.low}, high ${r.high}`}`,
    );
  }
  console.log(
    '  simulated motion per subject (pitch, deg; 3-6 Hz rms inside bouts; lean/tilt back from the opening posture; ' +
      'peak r within +-0.3 s, positive lag = the second follows):',
  );
  console.log(
    motionTable(s.motion)
      .split('\n')
      .map((l) => `    ${l}`)
      .join('\n'),
  );

  const plotArg =
    typeof v.plot === 'string' ? v.plot : v['plot-default'] ? 'reports/corpus-episodes.png' : null;
  if (plotArg) {
    // One intense, medium-length episode per subject: the most telling to look at.
    const chosen = (subjects ?? known).map((id) => {
      const eps = meta.episodes.filter((e) => e.subject === id);
      let best = eps[0];
      let bestScore = -1;
      for (const e of eps) {
        const plan = planOf(params, id, Number(e.id.slice(2)) - 1);
        const loud = Math.max(...plan.bouts.map((b) => b.loudness));
        const score = loud + (e.durationS >= 5 && e.durationS <= 12 ? 1 : 0);
        if (score > bestScore) {
          bestScore = score;
          best = e;
        }
      }
      return generateEpisode(params, id, Number(best.id.slice(2)) - 1);
    });
    const spec = episodesPlotSpec(
      chosen.map((c) => ({ episode: c.episode, f0: c.f0 })),
      `SIMULATED laughter episodes (seed ${seed}): energy + phones (black bar = high intensity), generated F0, torso and head angles`,
    );
    const png = await writePlot(spec, plotArg);
    console.log(`plot: ${png}`);
  }
}

await main();

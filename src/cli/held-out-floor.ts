/**
 * `npm run report:held-out-floor -- [--corpus data/corpus] [--subject s3] [--takes 2] [--json FILE]`
 * What the held-out subject's figures allow, on a SIMULATED corpus made by laughmotion's simulator.
 * Every episode of the subject is laughed again (same plan, respiratory drive and style, other random
 * draws: a perfect model of that subject) and moved in the style of each other subject (same laugh: a
 * perfect model of a training subject), and each is scored like a model against the corpus's take: the
 * laugh metrics of `npm run evaluate` (laugh-verdict.ts) and Table 1's errors (table1-floor.ts).
 */
import { readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { parseArgs } from 'node:util';
import { FormatError } from '../core/errors.ts';
import { Rng } from '../core/prng.ts';
import { FPS, STREAMS } from '../core/streams.ts';
import { readCorpus } from '../corpus/node/corpus-reader.ts';
import { episodeId, episodeTakes } from '../corpus/simulator/generate.ts';
import {
  GENERATOR_NAME,
  GENERATOR_VERSION,
  type SimulatorParams,
  validateParams,
} from '../corpus/simulator/params.ts';
import { vowelOnsets } from '../evaluation/laugh-metrics.ts';
import { type LaughSystem, laughSystem } from '../evaluation/laugh-verdict.ts';
import { laughMotion, MotionStats } from '../evaluation/motion-metrics.ts';
import { PAPER_TABLE1 } from '../evaluation/table1.ts';
import { type EpisodeTakes, type Table1Floor, table1Floor } from '../evaluation/table1-floor.ts';
import { FeatureCache } from '../models/node/feature-cache.ts';

const USAGE = `usage: npm run report:held-out-floor -- [--corpus DIR] [--subject ID] [--takes N] [--json FILE]
  --corpus   a corpus written by npm run corpus (default data/corpus)
  --subject  the held-out subject (default s3)
  --takes    other takes per episode (default 2)
  --json     also write the figures as JSON`;

function fail(msg: string): never {
  console.error(`held-out-floor: ${msg}\n${USAGE}`);
  process.exit(2);
}

async function main() {
  let v: Record<string, string | boolean | undefined>;
  try {
    v = parseArgs({
      options: {
        corpus: { type: 'string' },
        subject: { type: 'string' },
        takes: { type: 'string' },
        json: { type: 'string' },
        help: { type: 'boolean' },
      },
      strict: true,
    }).values;
  } catch (e) {
    fail((e as Error).message);
  }
  if (v.help) return console.log(USAGE);
  const dir = (v.corpus as string) ?? 'data/corpus';
  const subject = (v.subject as string) ?? 's3';
  const nTakes = Number(v.takes ?? 2);
  if (!Number.isInteger(nTakes) || nTakes < 1) fail(`--takes must be an integer >= 1, got "${v.takes}"`);
  const file = path.join(dir, 'corpus.json');
  let meta: { generator?: { name: string; version: string }; parameters?: SimulatorParams } | null = null;
  try {
    meta = JSON.parse(readFileSync(file, 'utf8'));
  } catch (e) {
    throw new FormatError(file, 'JSON', 'the corpus.json that npm run corpus writes', (e as Error).message);
  }
  const gen = meta?.generator;
  if (!meta || gen?.name !== GENERATOR_NAME || gen?.version !== GENERATOR_VERSION || !meta.parameters)
    throw new FormatError(
      file,
      'generator',
      `${GENERATOR_NAME} ${GENERATOR_VERSION} with its parameters (only this simulator can laugh an episode again)`,
      gen ? `${gen.name} ${gen.version}` : 'none',
    );
  const params = meta.parameters;
  validateParams(params, file);
  const corpus = await readCorpus(dir, { subjects: [subject] });
  const others = params.subjects.map((s) => s.id).filter((id) => id !== subject);
  if (!params.subjects.some((s) => s.id === subject) || corpus.episodes.length === 0)
    fail(`no episodes of subject "${subject}" in ${dir}`);
  const cache = new FeatureCache();
  const names = ['real', ...Array.from({ length: nTakes }, (_, k) => `take${k + 1}`), ...others];
  const stats = Object.fromEntries(names.map((n) => [n, new MotionStats(FPS)]));
  const takes: EpisodeTakes[] = [];
  const asOther: Record<string, EpisodeTakes[]> = Object.fromEntries(others.map((id) => [id, []]));
  for (const [n, ep] of corpus.episodes.entries()) {
    const index = Array.from({ length: 1000 }, (_, i) => i).find((i) => episodeId(i) === ep.id);
    if (index === undefined) fail(`${ep.subject}/${ep.id}: not an episode name the simulator writes`);
    const t = episodeTakes(params, subject, index, nTakes, others);
    // The corpus on disk must be the take regenerated here, or the floor would be of another corpus.
    let d = 0;
    for (let c = 0; c < STREAMS.length; c++) {
      const a = ep.motion.streams[c];
      const b = t.motion.streams[c];
      for (let k = 0; k < Math.min(a.length, b.length); k++) d = Math.max(d, Math.abs(a[k] - b[k]));
    }
    if (!(d < 1e-4))
      throw new FormatError(
        `${dir}/${ep.subject}/${ep.id}.motion.csv`,
        'motion',
        'the motion its corpus.json parameters regenerate',
        `max difference ${d} deg`,
      );
    const f = cache.features(ep);
    const onsets = vowelOnsets(ep.phones);
    const add = (name: string, m: typeof ep.motion) =>
      stats[name].add(m, f, { onsets, rng: new Rng(1).fork(`pulse:${ep.subject}/${ep.id}`) });
    add('real', ep.motion);
    for (const [k, m] of t.redrawn.entries()) add(`take${k + 1}`, m);
    for (const id of others) {
      add(id, t.asSubject[id]);
      asOther[id].push({ phones: ep.phones, motion: ep.motion, redrawn: [t.asSubject[id]] });
    }
    takes.push({ phones: ep.phones, motion: ep.motion, redrawn: t.redrawn });
    process.stderr.write(`\rtakes ${n + 1}/${corpus.episodes.length}`);
  }
  process.stderr.write('\n');
  const real = laughMotion(stats.real);
  const rows: { name: string; laugh: LaughSystem; table1: Table1Floor }[] = [
    {
      name: `${subject} again (other takes: a perfect model of ${subject})`,
      laugh: laughSystem(
        real,
        names.filter((n) => n.startsWith('take')).map((n) => laughMotion(stats[n])),
      ),
      table1: table1Floor(takes),
    },
    ...others.map((id) => ({
      name: `${subject}'s laughs moved as ${id} (a perfect model of ${id})`,
      laugh: laughSystem(real, [laughMotion(stats[id])]),
      table1: table1Floor(asOther[id]),
    })),
  ];
  const HP = STREAMS.indexOf('head_pitch');
  const TP = STREAMS.indexOf('torso_pitch');
  const f2 = (x: number) => x.toFixed(2);
  const f3 = (x: number) => x.toFixed(3);
  const pol = rows[0].laugh.pulseSync.polarity;
  console.log(
    `Held-out floor, SIMULATED corpus ${dir}, subject ${subject}: ${corpus.episodes.length} episodes, ${nTakes} other takes each`,
  );
  console.log(
    '| | sd ratio head / torso pitch | 3-6 Hz power ratio head / torso | energy -> torso r | head -> torso r | pulse sync | Table 1 f / a / e (mean) |',
  );
  console.log('|---|---|---|---|---|---|---|');
  console.log(
    `| real ${subject} | 1 / 1 | 1 / 1 | ${f2(real.energyTorso.r)} | ${f2(real.headTorso[0].r)} | ${f3(real.pulseSync[pol].excess)} (${pol}) | 0 |`,
  );
  for (const r of rows) {
    const t = r.table1;
    const m = (t.frequency.mean + t.amplitude.mean + t.energy.mean) / 3;
    console.log(
      `| ${r.name} | ${f2(r.laugh.sdRatio[HP])} / ${f2(r.laugh.sdRatio[TP])} | ${f2(r.laugh.bandPowerRatio[HP])} / ${f2(r.laugh.bandPowerRatio[TP])} | ${f2(r.laugh.energyTorso.r)} | ${f2(r.laugh.headTorso[0].r)} | ${f3(r.laugh.pulseSync.excess)} | ${f2(t.frequency.mean)} / ${f2(t.amplitude.mean)} / ${f2(t.energy.mean)} (${f3(m)}) |`,
    );
  }
  const p = PAPER_TABLE1.ctplhmm;
  console.log(
    `\nThe paper's CTPLHMM (real mocap): ${p.frequency[0]} / ${p.amplitude[0]} / ${p.energy[0]} (${f3((p.frequency[0] + p.amplitude[0] + p.energy[0]) / 3)}).`,
  );
  console.log('Table 1 per stream, other takes (frequency / amplitude / energy):');
  for (const [k, e] of Object.entries(rows[0].table1.perStream))
    console.log(`  ${k.padEnd(12)} ${e.map(f3).join(' / ')}`);
  if (v.json)
    writeFileSync(
      v.json as string,
      `${JSON.stringify({ corpus: dir, subject, takes: nTakes, real, rows: rows.map((r) => ({ ...r, laugh: { ...r.laugh, perSeed: undefined } })) }, null, 2)}\n`,
    );
}

main().catch((e) => {
  if (e instanceof FormatError) fail(e.message);
  throw e;
});

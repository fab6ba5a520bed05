/**
 * `npm run report:table1-floor -- [--corpus data/corpus] [--subject s3] [--takes 2] [--json FILE]`
 * Table 1's floor on a SIMULATED corpus: each episode of the subject laughed again by the simulator
 * (same laugh, same subject, other random draws), scored against the corpus's own take with the paper's
 * errors (evaluation/table1-floor.ts). Needs the corpus's corpus.json from laughmotion's simulator.
 */
import { readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { parseArgs } from 'node:util';
import { FormatError } from '../core/errors.ts';
import { STREAMS } from '../core/streams.ts';
import { episodeId, episodeTakes } from '../corpus/simulator/generate.ts';
import {
  GENERATOR_NAME,
  GENERATOR_VERSION,
  type SimulatorParams,
  validateParams,
} from '../corpus/simulator/params.ts';
import { type EpisodeTakes, table1Floor } from '../evaluation/table1-floor.ts';
import { PAPER_TABLE1 } from '../evaluation/table1.ts';
import { readMotionCsv } from '../formats/motion-csv.ts';

const USAGE = `usage: npm run report:table1-floor -- [--corpus DIR] [--subject ID] [--takes N] [--json FILE]
  --corpus   a corpus written by npm run corpus (default data/corpus)
  --subject  the subject scored (default s3, the held-out one)
  --takes    other takes per episode (default 2)
  --json     also write the figures as JSON`;

function fail(msg: string): never {
  console.error(`table1-floor: ${msg}\n${USAGE}`);
  process.exit(2);
}

function main() {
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
  const takes = Number(v.takes ?? 2);
  if (!Number.isInteger(takes) || takes < 1) fail(`--takes must be an integer >= 1, got "${v.takes}"`);
  const file = path.join(dir, 'corpus.json');
  const meta = JSON.parse(readFileSync(file, 'utf8'));
  const gen = meta?.generator;
  if (gen?.name !== GENERATOR_NAME || gen?.version !== GENERATOR_VERSION)
    throw new FormatError(
      file,
      'generator',
      `${GENERATOR_NAME} ${GENERATOR_VERSION} (only this simulator can laugh an episode again)`,
      gen ? `${gen.name} ${gen.version}` : 'none',
    );
  const params = meta.parameters as SimulatorParams;
  validateParams(params, file);
  const s = params.subjects.find((x) => x.id === subject);
  if (!s) fail(`no subject "${subject}" in ${file} (has ${params.subjects.map((x) => x.id).join(', ')})`);
  const all: EpisodeTakes[] = [];
  for (let i = 0; i < s.episodes; i++) {
    const t = episodeTakes(params, subject, i, takes);
    if (i === 0) {
      // The corpus on disk must be the take regenerated here, or the floor is of another corpus.
      const csv = path.join(dir, subject, `${episodeId(0)}.motion.csv`);
      const disk = readMotionCsv(readFileSync(csv), csv);
      let d = 0;
      for (let c = 0; c < STREAMS.length; c++)
        for (let k = 0; k < Math.min(disk.streams[c].length, t.motion.streams[c].length); k++)
          d = Math.max(d, Math.abs(disk.streams[c][k] - t.motion.streams[c][k]));
      if (!(d < 1e-4))
        throw new FormatError(
          csv,
          'motion',
          'the motion its corpus.json parameters regenerate',
          `max diff ${d} deg`,
        );
    }
    all.push(t);
    if ((i + 1) % 10 === 0 || i + 1 === s.episodes) process.stderr.write(`\rtakes ${i + 1}/${s.episodes}`);
  }
  process.stderr.write('\n');
  const floor = table1Floor(all);
  const f3 = (x: number) => x.toFixed(3);
  const row = (name: string, f: number, a: number, e: number) =>
    `| ${name} | ${f3(f)} | ${f3(a)} | ${f3(e)} | ${f3((f + a + e) / 3)} |`;
  console.log(
    `Table 1 floor, SIMULATED corpus ${dir}, subject ${subject}: ${floor.episodes} episodes x ${takes} other takes`,
  );
  console.log('| | frequency | amplitude | energy | mean |\n|---|---|---|---|---|');
  console.log(
    `| another take of the same laugh (mean (std)) | ${f3(floor.frequency.mean)} (${f3(floor.frequency.std)}) | ${f3(floor.amplitude.mean)} (${f3(floor.amplitude.std)}) | ${f3(floor.energy.mean)} (${f3(floor.energy.std)}) | ${f3((floor.frequency.mean + floor.amplitude.mean + floor.energy.mean) / 3)} |`,
  );
  for (const [k, p] of Object.entries(PAPER_TABLE1))
    console.log(row(`paper ${k} (real mocap)`, p.frequency[0], p.amplitude[0], p.energy[0]));
  console.log('\nper stream (frequency / amplitude / energy):');
  for (const [k, e] of Object.entries(floor.perStream))
    console.log(`  ${k.padEnd(12)} ${e.map(f3).join(' / ')}`);
  if (v.json)
    writeFileSync(
      v.json as string,
      `${JSON.stringify({ corpus: dir, subject, takes, ...floor }, null, 2)}\n`,
    );
}

try {
  main();
} catch (e) {
  if (e instanceof FormatError) fail(e.message);
  throw e;
}

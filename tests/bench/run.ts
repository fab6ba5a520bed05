/**
 * `npm run bench [-- [--quick] [--save-reference] [filter...]]`: runs every tests/bench/*.bench.ts,
 * prints its figures beside the reference run and writes tests/bench/last-run.json.
 * `--save-reference` stores this run's figures in the reference, by figure id: a filtered run
 * (`npm run bench -- synthesis --save-reference`) replaces only its own figures and keeps the rest;
 * each stored figure records when it was saved.
 */
import { existsSync, readdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { cpus } from 'node:os';
import type { Bench, BenchFigure } from './bench-api.ts';

const here = dirname(fileURLToPath(import.meta.url));
const args = process.argv.slice(2);
const quick = args.includes('--quick');
const save = args.includes('--save-reference');
const filters = args.filter((a) => !a.startsWith('--'));

const refPath = join(here, 'reference.json');
type StoredFigure = BenchFigure & { savedAt?: string };
interface RunFile {
  date: string;
  machine: string;
  node: string;
  figures: StoredFigure[];
}
const reference: RunFile | null = existsSync(refPath) ? JSON.parse(readFileSync(refPath, 'utf8')) : null;
const refById = new Map((reference?.figures ?? []).map((f) => [f.id, f]));

const fmt = (v: number) =>
  Math.abs(v) >= 1000 || (Math.abs(v) < 0.01 && v !== 0) ? v.toExponential(3) : v.toPrecision(4);

const files = readdirSync(here)
  .filter((f) => f.endsWith('.bench.ts'))
  .filter((f) => filters.length === 0 || filters.some((x) => f.includes(x)))
  .sort();
const all: BenchFigure[] = [];
console.log(`laughmotion bench: ${files.length} file(s), ${cpus().length} cores, node ${process.version}`);
if (reference) console.log(`reference run: ${reference.date} on ${reference.machine}`);
else console.log('no reference run stored yet (run with --save-reference to store one)');
for (const file of files) {
  console.log(`\n## ${file}`);
  const mod = (await import(pathToFileURL(join(here, file)).href)) as { default: Bench };
  let figures: BenchFigure[];
  try {
    figures = await mod.default({ quick });
  } catch (err) {
    console.log(`  FAILED: ${(err as Error).stack ?? err}`);
    process.exitCode = 1;
    continue;
  }
  for (const f of figures) {
    all.push(f);
    const ref = refById.get(f.id);
    const refText = ref
      ? `ref ${fmt(ref.value)} (x${fmt(f.value / ref.value)}${ref.savedAt ? `, ${ref.savedAt.slice(0, 16)}` : ''})`
      : 'ref -';
    const base = f.baseline
      ? ` | ${f.baseline.label} ${fmt(f.baseline.value)} (ratio ${fmt(f.value / f.baseline.value)})`
      : '';
    console.log(`  ${f.label}: ${fmt(f.value)} ${f.unit} [${f.better} is better] | ${refText}${base}`);
    if (f.note) console.log(`    ${f.note}`);
  }
}
const run: RunFile = {
  date: new Date().toISOString(),
  machine: `${cpus().length} x ${cpus()[0]?.model ?? 'cpu'}`,
  node: process.version,
  figures: all,
};
writeFileSync(join(here, 'last-run.json'), `${JSON.stringify(run, null, 2)}\n`);
if (save) {
  const fresh = new Map(all.map((f) => [f.id, { ...f, savedAt: run.date }]));
  const kept = (reference?.figures ?? [])
    .filter((f) => !fresh.has(f.id))
    .map((f) => ({ ...f, savedAt: f.savedAt ?? reference?.date }));
  const merged: RunFile = { ...run, figures: [...kept, ...fresh.values()] };
  writeFileSync(refPath, `${JSON.stringify(merged, null, 2)}\n`);
  console.log(
    `\nstored ${fresh.size} figure(s) in the reference (${kept.length} kept from earlier runs): ${refPath}`,
  );
}

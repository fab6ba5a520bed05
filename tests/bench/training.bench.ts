/**
 * Full training of the default bundle (`npm run train -- --corpus data/corpus --train-subjects s1,s2 --seed 1`)
 * through the library pipeline (src/models/node/train-pipeline.ts) on 2 worker threads, features from the
 * cache. Several minutes, so opt-in: it runs only when named, `npm run bench -- training`; --quick trains
 * the quick bundle. Figures: wall-clock and CPU seconds (all threads) with the load average beside them
 * (the machine may be shared), and whether the bundle equals models/default.json. Simulated corpus.
 */
import { existsSync, readFileSync } from 'node:fs';
import { loadavg } from 'node:os';
import { trainCarriedCorpus } from '../../src/models/node/train-pipeline.ts';
import type { Bench, BenchFigure } from './bench-api.ts';

const CORPUS = 'data/corpus';
const SHIPPED = 'models/default.json';

/** What training decides (everything but the provenance's date, timings, commit and notes). */
function decided(text: string): string {
  const b = JSON.parse(text);
  const { finalLogLik, heldOut } = b.provenance;
  b.provenance = { finalLogLik, heldOut };
  return JSON.stringify(b);
}

const bench: Bench = async ({ quick }) => {
  const named = process.argv.slice(2).some((a) => !a.startsWith('--') && 'training.bench.ts'.includes(a));
  if (!named) {
    console.log('  skipped (several minutes): run it by name, npm run bench -- training');
    return [];
  }
  if (!existsSync(CORPUS)) {
    console.log(`  skipped: no ${CORPUS} (npm run corpus)`);
    return [];
  }
  const load0 = loadavg()[0];
  const cpu0 = process.cpuUsage();
  const run = await trainCarriedCorpus({
    corpusDir: CORPUS,
    trainSubjects: ['s1', 's2'],
    seed: 1,
    quick,
    workers: 2,
  });
  const cpu = process.cpuUsage(cpu0);
  const cpuSeconds = (cpu.user + cpu.system) / 1e6;
  const load1 = loadavg()[0];
  const s = run.seconds;
  const same =
    quick || !existsSync(SHIPPED)
      ? 'not compared'
      : decided(run.text) === decided(readFileSync(SHIPPED, 'utf8'))
        ? `equals ${SHIPPED}`
        : `DIFFERS from ${SHIPPED}`;
  const note = `corpus ${s.read.toFixed(1)} s, features ${s.features.toFixed(1)} s, training ${s.training.toFixed(1)} s, held-out ${s.heldOut.toFixed(1)} s; load average ${load0.toFixed(1)} -> ${load1.toFixed(1)}; bundle ${same}`;
  const id = quick ? 'training.default.quick' : 'training.default';
  const figures: BenchFigure[] = [
    {
      id: `${id}.seconds`,
      label: `${quick ? 'Quick' : 'Full'} training of the default bundle (simulated s1+s2, 2 workers), wall`,
      value: s.total,
      unit: 's',
      better: 'lower',
      note,
    },
    {
      id: `${id}.cpu.seconds`,
      label: `${quick ? 'Quick' : 'Full'} training of the default bundle, CPU (all threads)`,
      value: cpuSeconds,
      unit: 's',
      better: 'lower',
    },
  ];
  return figures;
};
export default bench;

/**
 * Synthesis speed: 60 s of laughter (random phones over the whole inventory, laughter-like pitch
 * and energy at 125 fps) from the shipped bundle models/default.json, per model type and output mode,
 * single thread. The figure is the median CPU time of the timed runs after warm-up (process.cpuUsage: the
 * machine may be shared, and CPU time is what one core spends); the CPU best and the wall-clock median and
 * best are in the note (on a loaded machine the CPU time too grows with the contention for the core's caches).
 * Split from models.bench.ts so that `npm run bench -- synthesis` times synthesis alone.
 */
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { PHONES } from '../../src/core/phonemes.ts';
import { Rng } from '../../src/core/prng.ts';
import type { AudioFeatures, PhoneSegment } from '../../src/core/types.ts';
import { parseBundle } from '../../src/models/bundle.ts';
import { synthesize } from '../../src/synthesis/synthesize.ts';
import type { Bench, BenchFigure } from './bench-api.ts';
import { REPO } from './python-env.ts';
import { median } from '../../src/core/median.ts';

function randomPhones(seconds: number, rng: Rng): PhoneSegment[] {
  const out: PhoneSegment[] = [];
  let t = 0;
  while (t < seconds) {
    const label = PHONES[rng.int(PHONES.length)];
    const d = Math.min(seconds - t, 0.08 + 0.5 * rng.next());
    out.push({
      label,
      intensity: label === 'sil' ? null : rng.next() < 0.5 ? 'low' : 'high',
      start: t,
      end: t + d,
    });
    t += d;
  }
  return out;
}

function laughFeatures(seconds: number, rng: Rng): AudioFeatures {
  const n = Math.round(seconds * 125);
  const pitchHz = new Float64Array(n);
  const energyDb = new Float64Array(n);
  for (let k = 0; k < n; k++) {
    const pulse = Math.max(0, Math.sin((2 * Math.PI * 4.5 * k) / 125));
    energyDb[k] = 50 + 25 * pulse + rng.normal(0, 1);
    pitchHz[k] = pulse > 0.3 ? 200 + 150 * pulse : 0;
  }
  return { fps: 125, pitchHz, energyDb };
}

const bench: Bench = async ({ quick }) => {
  const path = join(REPO, 'models/default.json');
  if (!existsSync(path))
    throw new Error('models/default.json is missing: run `npm run train` (models/README.md)');
  const bundle = parseBundle(readFileSync(path, 'utf8'), path);
  const rng = new Rng(5);
  const phones = randomPhones(60, rng);
  const features = laughFeatures(60, rng);
  const runs = quick ? 15 : 60;
  const figures: BenchFigure[] = [];
  for (const model of ['lhmm', 'tplhmm', 'ctplhmm'] as const) {
    for (const output of ['means', 'smooth'] as const) {
      const run = () => synthesize(bundle, { phones, features }, { model, seed: 1, output });
      for (let i = 0; i < 5; i++) run();
      const wall: number[] = [];
      const cpu: number[] = [];
      for (let i = 0; i < runs; i++) {
        const c0 = process.cpuUsage();
        const t0 = performance.now();
        run();
        wall.push(performance.now() - t0);
        const c = process.cpuUsage(c0);
        cpu.push((c.user + c.system) / 1000);
      }
      const ms = median(cpu);
      figures.push({
        id: `models.synth60s.${model}.${output}.ms`,
        label: `synthesize 60 s of laughter, ${model}, ${output} (${phones.length} phones, with features; CPU ms, median of ${runs})`,
        value: ms,
        unit: 'ms',
        better: 'lower',
        note: `CPU best ${Math.min(...cpu).toFixed(2)} ms; wall median ${median(wall).toFixed(2)} ms, wall best ${Math.min(...wall).toFixed(2)} ms; ${(60000 / ms).toFixed(0)}x real time on one core${model === 'ctplhmm' ? ' (aim <= 6 ms, 10,000x)' : ''}`,
      });
    }
  }
  return figures;
};
export default bench;

/**
 * Read/parse speed of one 37 s episode (the longest in the paper's corpus) in each format: TextGrid
 * (long format, a phone every 0.2 s), motion CSV at 125 fps, WAV 44.1 kHz 16-bit mono, BVH (the
 * laughmotion rig), plus the writers. The WAV figures carry the wavefile engine as a same-run baseline. Figures in ms per file and MB/s.
 */
import { Rng } from '../../src/core/prng.ts';
import type { Motion, PhoneSegment } from '../../src/core/types.ts';
import { parseBvh, writeBvh } from '../../src/formats/bvh.ts';
import { bvhToMotion, motionToBvh } from '../../src/formats/bvh-motion.ts';
import { readLaughTextGrid, writeLaughTextGrid } from '../../src/formats/laugh-textgrid.ts';
import { readMotionCsv, writeMotionCsv } from '../../src/formats/motion-csv.ts';
import { decodeWav, encodeWav } from '../../src/formats/wav.ts';
import { type Bench, type BenchFigure, timeIt } from './bench-api.ts';

const SECONDS = 37;

function episode() {
  const rng = new Rng('formats-bench');
  const rate = 44100;
  const audio = {
    sampleRate: rate,
    channels: [Float32Array.from({ length: SECONDS * rate }, () => rng.uniform(-0.5, 0.5))],
  };
  const phones: PhoneSegment[] = [];
  const labels = ['fricative', 'a', 'fricative', 'e', 'sil'] as const;
  for (let t = 0, k = 0; t < SECONDS - 1e-9; t += 0.2, k++) {
    const label = labels[k % labels.length];
    phones.push({
      label,
      intensity: label === 'sil' ? null : k % 2 ? 'low' : 'high',
      start: t,
      end: Math.min(SECONDS, t + 0.2),
    });
  }
  const n = SECONDS * 125 + 1;
  const motion: Motion = {
    fps: 125,
    streams: Array.from({ length: 6 }, (_, s) =>
      Float64Array.from({ length: n }, (_, k) => 5 * Math.sin((s + 1) * k * 0.01)),
    ),
  };
  return { audio, phones, motion };
}

const bench: Bench = async ({ quick }) => {
  const repeat = quick ? 2 : 5;
  const { audio, phones, motion } = episode();
  const enc = new TextEncoder();
  const tg = enc.encode(writeLaughTextGrid(phones, { xmax: SECONDS }));
  const csv = enc.encode(writeMotionCsv(motion));
  const wav = encodeWav(audio, { bitDepth: 16 });
  const bvh = enc.encode(writeBvh(motionToBvh(motion)));
  const figures: BenchFigure[] = [];
  const add = async (
    id: string,
    label: string,
    bytes: number,
    fn: () => unknown,
    baseline?: () => unknown,
  ) => {
    const { seconds } = await timeIt(fn, repeat);
    const mb = (bytes / 1e6).toFixed(2);
    const base = baseline ? (await timeIt(baseline, quick ? 1 : 2)).seconds : null;
    figures.push({
      id: `${id}.ms`,
      label: `${label} (${mb} MB)`,
      value: seconds * 1000,
      unit: 'ms',
      better: 'lower',
      ...(base === null ? {} : { baseline: { label: 'wavefile engine', value: base * 1000 } }),
    });
    figures.push({
      id: `${id}.mbps`,
      label: `${label} throughput`,
      value: bytes / 1e6 / seconds,
      unit: 'MB/s',
      better: 'higher',
    });
  };
  await add('formats.textgrid.read', 'read 37 s TextGrid', tg.length, () =>
    readLaughTextGrid(tg, 'bench.TextGrid'),
  );
  await add('formats.csv.read', 'read 37 s motion CSV at 125 fps', csv.length, () =>
    readMotionCsv(csv, 'bench.csv'),
  );
  await add(
    'formats.wav.read',
    'decode 37 s WAV 44.1 kHz 16-bit',
    wav.length,
    () => decodeWav(wav, 'bench.wav'),
    () => decodeWav(wav, 'bench.wav', { engine: 'wavefile' }),
  );
  await add('formats.bvh.read', 'read 37 s BVH + map to 6 angles', bvh.length, () =>
    bvhToMotion(parseBvh(bvh, 'bench.bvh')),
  );
  await add(
    'formats.wav.write',
    'encode 37 s WAV 44.1 kHz 16-bit',
    wav.length,
    () => encodeWav(audio),
    () => encodeWav(audio, { engine: 'wavefile' }),
  );
  await add('formats.csv.write', 'write 37 s motion CSV', csv.length, () => writeMotionCsv(motion));
  await add('formats.textgrid.write', 'write 37 s TextGrid', tg.length, () => writeLaughTextGrid(phones));
  return figures;
};
export default bench;

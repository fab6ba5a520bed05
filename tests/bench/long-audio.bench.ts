/**
 * Memory and time of the analysis of a long recording: a 10-minute WAV (44.1 kHz 16-bit mono, a
 * seeded synthetic laugh: voiced bursts, breath, pauses) analysed on the whole-file path (decoded whole,
 * frames on every core) and in blocks from disk (analyse-wav-file.ts), each in its own process; and
 * `npm run analyze` with its transcription both ways. Figures: peak RSS (MB) and seconds.
 * `--quick`: a 2-minute file.
 */
import { execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { Rng } from '../../src/core/prng.ts';
import { encodeWav } from '../../src/formats/wav.ts';
import type { Bench, BenchFigure } from './bench-api.ts';

const FS = 44100;

function laughWav(seconds: number): Uint8Array {
  const rng = new Rng('long-audio');
  const x = new Float32Array(Math.round(seconds * FS));
  let t = 0.5;
  while (t < seconds - 1) {
    // A bout of 3-12 calls at 4-5 per second, then a pause.
    const calls = 3 + rng.int(10);
    for (let c = 0; c < calls && t < seconds - 1; c++, t += 0.2 + 0.05 * rng.next()) {
      const f0 = 200 + 300 * rng.next();
      const len = Math.round((0.08 + 0.06 * rng.next()) * FS);
      const at = Math.round(t * FS);
      let ph = 0;
      for (let i = 0; i < len; i++) {
        ph += (2 * Math.PI * f0 * (1 - (0.2 * i) / len)) / FS;
        let s = 0;
        for (let h = 1; h <= 5; h++) s += Math.sin(h * ph) / h;
        x[at + i] += 0.3 * s * Math.sin((Math.PI * i) / len);
      }
    }
    t += 1 + 3 * rng.next();
  }
  for (let i = 0; i < x.length; i++) x[i] += 0.005 * rng.normal();
  return encodeWav({ sampleRate: FS, channels: [x] }, { bitDepth: 16 });
}

function measure(mode: string, file: string): { seconds: number; maxRssMb: number; voiced: number } {
  const out = execFileSync(
    process.execPath,
    ['--import', 'tsx', path.join(import.meta.dirname, 'long-audio-child.ts'), mode, file],
    { encoding: 'utf8', maxBuffer: 1 << 20 },
  );
  return JSON.parse(out.trim().split('\n').pop() as string);
}

const bench: Bench = async ({ quick }) => {
  const minutes = quick ? 2 : 10;
  const dir = mkdtempSync(path.join(os.tmpdir(), 'lm-long-audio-'));
  const file = path.join(dir, `laugh-${minutes}min.wav`);
  try {
    writeFileSync(file, laughWav(minutes * 60));
    const figures: BenchFigure[] = [];
    const runs: [string, string][] = [
      ['whole', 'analysis, whole file in memory (frames on every core)'],
      ['blocks', 'analysis in blocks from disk'],
      ['analyze-whole', 'npm run analyze steps on the whole-file path (with transcription)'],
      ['analyze', 'npm run analyze (blocks for a long WAV, with transcription)'],
    ];
    const voiced = new Set<number>();
    for (const [mode, label] of runs) {
      const m = measure(mode, file);
      if (m.voiced) voiced.add(m.voiced);
      const id = `analysis.long-audio.${quick ? 'quick.' : ''}${mode}`;
      figures.push(
        {
          id: `${id}.peak-rss`,
          label: `${minutes}-min WAV, ${label}: peak RSS`,
          value: m.maxRssMb,
          unit: 'MB',
          better: 'lower',
        },
        {
          id: `${id}.seconds`,
          label: `${minutes}-min WAV, ${label}: time`,
          value: m.seconds,
          unit: 's',
          better: 'lower',
        },
      );
    }
    if (voiced.size > 1)
      throw new Error(`the paths disagree on the voiced frames: ${[...voiced].join(' vs ')}`);
    return figures;
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
};

export default bench;

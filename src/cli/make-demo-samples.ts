/**
 * `npx tsx src/cli/make-demo-samples.ts [--corpus data/corpus] [--out public/static/samples]`
 * Makes the demo page's small samples from the SIMULATED corpus: a few short episodes (held-out
 * subject s3 first), audio as 22.05 kHz mono 16-bit WAV, their TextGrid as is, motion CSV at
 * 125 fps with 3 decimals, and index.json. Generates the corpus (seed 1, `npm run corpus`) when
 * the folder is missing.
 */
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { parseArgs } from 'node:util';
import type { PhoneSegment } from '../core/types.ts';
import { readLaughTextGrid } from '../formats/laugh-textgrid.ts';
import { readMotionCsv, writeMotionCsv } from '../formats/motion-csv.ts';
import { decodeWav, encodeWav } from '../formats/wav.ts';

const { values } = parseArgs({
  options: {
    corpus: { type: 'string', default: 'data/corpus' },
    out: { type: 'string', default: 'public/static/samples' },
  },
});
const corpus = values.corpus!;
const out = values.out!;

if (!existsSync(path.join(corpus, 'corpus.json'))) {
  console.log(`no corpus in ${corpus}: generating it (npm run corpus -- --out ${corpus})`);
  execFileSync(process.execPath, ['--import', 'tsx', 'src/cli/corpus.ts', '--out', corpus, '--quiet'], {
    stdio: 'inherit',
  });
}

/** 2:1 decimation after a 63-tap windowed-sinc low-pass at 0.45 of the new Nyquist... of the old rate / 4. */
function halfRate(x: Float32Array): Float32Array {
  const taps = 63;
  const h = new Float64Array(taps);
  const fc = 0.225; // cycles/sample at the input rate: 9.9 kHz at 44.1 kHz
  let sum = 0;
  for (let i = 0; i < taps; i++) {
    const m = i - (taps - 1) / 2;
    const sinc = m === 0 ? 2 * fc : Math.sin(2 * Math.PI * fc * m) / (Math.PI * m);
    const w =
      0.42 - 0.5 * Math.cos((2 * Math.PI * i) / (taps - 1)) + 0.08 * Math.cos((4 * Math.PI * i) / (taps - 1));
    h[i] = sinc * w;
    sum += h[i];
  }
  const y = new Float32Array(Math.floor(x.length / 2));
  for (let n = 0; n < y.length; n++) {
    let acc = 0;
    for (let i = 0; i < taps; i++) {
      const j = 2 * n + i - (taps - 1) / 2;
      if (j >= 0 && j < x.length) acc += h[i] * x[j];
    }
    y[n] = acc / sum;
  }
  return y;
}

interface Candidate {
  subject: string;
  id: string;
  duration: number;
  score: number;
  phones: PhoneSegment[];
}

const subjects = readdirSync(corpus).filter((d) => existsSync(path.join(corpus, d)) && /^s\d+$/.test(d));
const picks: Candidate[] = [];
const plan: [string, number][] = [
  ['s3', 2],
  ['s1', 1],
  ['s2', 1],
];
for (const [subject, count] of plan) {
  if (!subjects.includes(subject)) continue;
  const cands: Candidate[] = [];
  for (const f of readdirSync(path.join(corpus, subject))
    .filter((f) => f.endsWith('.TextGrid'))
    .sort()) {
    const id = f.replace(/\.TextGrid$/, '');
    const tg = readLaughTextGrid(readFileSync(path.join(corpus, subject, f)), f);
    const duration = tg.phones.at(-1)?.end ?? 0;
    if (duration < 3.5 || duration > 8) continue;
    const voiced = tg.phones.filter((p) => p.label !== 'sil');
    const high = voiced.filter((p) => p.intensity === 'high').length;
    // Lively and varied: many laugh syllables, some high intensity, several phone classes.
    const classes = new Set(voiced.map((p) => p.label)).size;
    cands.push({
      subject,
      id,
      duration,
      score: voiced.length / duration + high * 0.3 + classes,
      phones: tg.phones,
    });
  }
  cands.sort((a, b) => b.score - a.score);
  picks.push(...cands.slice(0, count));
}
if (picks.length === 0) throw new Error(`no episodes of 3.5-8 s found in ${corpus}`);

rmSync(out, { recursive: true, force: true });
mkdirSync(out, { recursive: true });
const index = [];
for (const p of picks) {
  const base = `${p.subject}-${p.id}`;
  const dir = path.join(corpus, p.subject);
  const audio = decodeWav(readFileSync(path.join(dir, `${p.id}.wav`)), `${p.id}.wav`);
  let mono = audio.channels[0];
  if (audio.channels.length > 1) {
    mono = new Float32Array(mono.length);
    for (const ch of audio.channels)
      for (let i = 0; i < ch.length; i++) mono[i] += ch[i] / audio.channels.length;
  }
  let rate = audio.sampleRate;
  if (rate >= 44100) {
    mono = halfRate(mono);
    rate /= 2;
  }
  writeFileSync(
    path.join(out, `${base}.wav`),
    encodeWav({ sampleRate: rate, channels: [mono] }, { bitDepth: 16 }),
  );
  writeFileSync(path.join(out, `${base}.TextGrid`), readFileSync(path.join(dir, `${p.id}.TextGrid`)));
  const motion = readMotionCsv(readFileSync(path.join(dir, `${p.id}.motion.csv`)), `${p.id}.motion.csv`);
  writeFileSync(path.join(out, `${base}.motion.csv`), writeMotionCsv(motion, { digits: 3 }));
  const high = p.phones.filter((x) => x.intensity === 'high').length;
  index.push({
    id: base,
    title: `Subject ${p.subject.slice(1)}${p.subject === 's3' ? ' (held out)' : ''}, ${p.id} · ${p.duration.toFixed(1)} s`,
    subject: p.subject,
    duration: Number(p.duration.toFixed(3)),
    phones: p.phones.length,
    highIntensityPhones: high,
    wav: `samples/${base}.wav`,
    textGrid: `samples/${base}.TextGrid`,
    motionCsv: `samples/${base}.motion.csv`,
  });
  console.log(`${base}: ${p.duration.toFixed(2)} s, ${p.phones.length} phones (${high} high)`);
}
writeFileSync(
  path.join(out, 'index.json'),
  `${JSON.stringify({ simulated: true, source: 'SIMULATED corpus (npm run corpus, default seed 1): these are not recordings of people', samples: index }, null, 2)}\n`,
);
console.log(`wrote ${index.length} samples to ${out}`);

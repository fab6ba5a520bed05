/**
 * Fuzz targets: a seed corpus of well-formed inputs and the reader chain a user's file goes through.
 * Inputs up to ~1 MB; every target must fail only with FormatError.
 */
import { readFileSync } from 'node:fs';
import type { Rng } from '../../src/core/prng.ts';
import type { AudioData } from '../../src/core/types.ts';
import { parseBvh } from '../../src/formats/bvh.ts';
import { bvhToMotion } from '../../src/formats/bvh-motion.ts';
import { readLaughTextGrid } from '../../src/formats/laugh-textgrid.ts';
import { readMotionCsv } from '../../src/formats/motion-csv.ts';
import { audioWarnings, decodeWav, encodeWav } from '../../src/formats/wav.ts';
import { type Bundle, parseBundle } from '../../src/models/bundle.ts';
import { parseManifest } from '../../src/study/manifest.ts';
import { synthesize } from '../../src/synthesis/synthesize.ts';
import { parseSidecar } from '../../src/transcription/phone-model.ts';
import { makeManifest } from '../study/fixture.ts';
import { capped, mutateBytes, mutateJson, mutateText } from './mutators.ts';
import { studyApiTarget } from './study-api-target.ts';

export type FuzzInput = string | Uint8Array;

export interface FuzzTarget {
  name: string;
  /** Inputs of the full campaign (the figures reported for it). */
  fullN: number;
  /** Builds the damaged input number `i` from the seeds. */
  input(rng: Rng): FuzzInput;
  /** The reader chain; the returned value (awaited) is kept alive while memory is measured. */
  run(input: FuzzInput): unknown;
  /** Set-up before the first input (not measured), e.g. a server to send requests to. */
  prepare?(): Promise<void>;
  /** Tear-down after the last input. */
  dispose?(): Promise<void>;
}

const text = (p: string) => readFileSync(p, 'utf8');
const pickSeed = <T>(rng: Rng, seeds: readonly T[]): T => seeds[rng.int(seeds.length)];
const asText = (x: FuzzInput) => (typeof x === 'string' ? x : new TextDecoder().decode(x));

/** BVH nesting: n joints each opened inside the previous one. */
const bvhDeep = (n: number): [string, string] => [
  Array.from(
    { length: n },
    (_, i) => `JOINT f${i}\n{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n`,
  ).join(''),
  '}\n'.repeat(n),
];

function textTarget(
  name: string,
  seeds: string[],
  run: (x: FuzzInput) => unknown,
  deep?: (n: number) => [string, string],
): FuzzTarget {
  return {
    name,
    fullN: 100_000,
    input: (rng) => {
      const m = capped(mutateText(pickSeed(rng, seeds), rng, deep));
      // A third as UTF-16 (with or without BOM), as Praat may write.
      if (typeof m === 'string' && rng.int(3) === 0) {
        const le = rng.int(2) === 0;
        const b = new Uint8Array(2 + 2 * m.length);
        b[0] = le ? 0xff : 0xfe;
        b[1] = le ? 0xfe : 0xff;
        for (let i = 0; i < m.length; i++) {
          const c = m.charCodeAt(i);
          b[2 + 2 * i] = le ? c & 255 : c >> 8;
          b[3 + 2 * i] = le ? c >> 8 : c & 255;
        }
        return capped(rng.int(4) === 0 ? b.subarray(2) : b);
      }
      return m;
    },
    run,
  };
}

function wavSeeds(): Uint8Array[] {
  const fromDisk = [
    'tests/fixtures/handmade-corpus/s01/ep01.wav',
    'tests/fixtures/handmade-corpus/s01/ep10.wav',
  ].map((p) => new Uint8Array(readFileSync(p)));
  const tone = (n: number, g: number) => Float32Array.from({ length: n }, (_, i) => g * Math.sin(i / 7));
  const st: AudioData = { sampleRate: 16000, channels: [tone(800, 0.5), tone(800, -0.5)] };
  const made = (['32f', '64f', 24, 8, 16] as const).map((bitDepth) => encodeWav(st, { bitDepth }));
  // WAVE_FORMAT_EXTENSIBLE header variant: 40-byte fmt with the float sub-format.
  const ext = encodeWav({ sampleRate: 8000, channels: [tone(400, 0.3)] }, { bitDepth: '32f' });
  const body = ext.subarray(44);
  const x = new Uint8Array(12 + 8 + 40 + 8 + body.length);
  const dv = new DataView(x.buffer);
  x.set(ext.subarray(0, 12));
  x.set([0x66, 0x6d, 0x74, 0x20], 12);
  dv.setUint32(16, 40, true);
  x.set(ext.subarray(20, 36), 20);
  dv.setUint16(20, 0xfffe, true);
  dv.setUint16(36, 22, true);
  dv.setUint16(44, 3, true);
  x.set([0x64, 0x61, 0x74, 0x61], 60);
  dv.setUint32(64, body.length, true);
  x.set(body, 68);
  dv.setUint32(4, x.length - 8, true);
  return [...fromDisk, ...made, x];
}

/** The shipped bundle reduced to two trained generators (the others fall back), so one parse is cheap. */
function reducedBundle(): string {
  const b = JSON.parse(text('models/default.json')) as Bundle;
  for (const [key, g] of Object.entries(b.generators)) {
    if (key === 'sil' || key === 'a:low') continue;
    b.generators[key] = {
      ...g,
      fallback: { to: 'a:low', reason: 'fuzz seed' },
      lhmm: null,
      tplhmm: null,
      ctplhmm: null,
      posture: null,
      logLik: null,
    };
  }
  return JSON.stringify(b);
}

const PHONES_1S = [
  { label: 'sil' as const, intensity: null, start: 0, end: 0.2 },
  { label: 'a' as const, intensity: 'high' as const, start: 0.2, end: 0.6 },
  { label: 'ne' as const, intensity: 'low' as const, start: 0.6, end: 1 },
];

export function makeTargets(): Record<string, FuzzTarget> {
  const bvhSeeds = [
    text('tests/fixtures/formats/mixamo-laugh.bvh'),
    text('tests/fixtures/handmade-corpus/s01/ep10.bvh'),
  ];
  const csvSeeds = [
    text('tests/fixtures/handmade-corpus/s02/laugh_b.motion.csv'),
    text('tests/fixtures/handmade-corpus/s01/ep02.motion.csv').split('\n').slice(0, 40).join('\n'),
  ];
  const tgSeeds = [
    text('tests/fixtures/formats/praat-long.TextGrid'),
    text('tests/fixtures/formats/praat-short.TextGrid'),
    text('tests/fixtures/handmade-corpus/s01/ep01.TextGrid'),
  ];
  const wavs = wavSeeds();
  // Offsets of the RIFF size, fmt fields and data size in a canonical header.
  const wavHot = [4, 16, 20, 22, 24, 28, 32, 34, 40];
  const manifestSeeds = [
    JSON.stringify(makeManifest('pairwise', 3)),
    JSON.stringify(makeManifest('likert', 2)),
  ];
  const sidecar = text('models/phones.json');
  let bundleSeed: string | null = null;
  const models = ['lhmm', 'tplhmm', 'ctplhmm'] as const;
  let runs = 0;
  return {
    bvh: textTarget('bvh', bvhSeeds, (x) => bvhToMotion(parseBvh(x, 'f.bvh'), { file: 'f.bvh' }), bvhDeep),
    csv: textTarget('csv', csvSeeds, (x) => readMotionCsv(x, 'f.csv')),
    textgrid: textTarget(
      'textgrid',
      tgSeeds,
      (x) => readLaughTextGrid(x, 'f.TextGrid'),
      (n) => ['"IntervalTier" "x" 0 1 1 0 1 "" '.repeat(Math.min(n, 2000)), ''],
    ),
    wav: {
      name: 'wav',
      fullN: 100_000,
      input: (rng) => capped(mutateBytes(pickSeed(rng, wavs), rng, wavHot)),
      run: (x) => {
        const bytes = typeof x === 'string' ? new TextEncoder().encode(x) : x;
        const a = decodeWav(bytes, 'f.wav');
        return [a, audioWarnings(a, 'f.wav')];
      },
    },
    manifest: {
      name: 'manifest',
      fullN: 100_000,
      input: (rng) => capped(mutateJson(pickSeed(rng, manifestSeeds), rng)),
      run: (x) => parseManifest(asText(x), 'manifest.json'),
    },
    phones: {
      name: 'phones',
      fullN: 100_000,
      input: (rng) => capped(mutateJson(sidecar, rng)),
      run: (x) => parseSidecar(asText(x), 'phones.json'),
    },
    bundle: {
      name: 'bundle',
      fullN: 20_000,
      input: (rng) => {
        bundleSeed ??= reducedBundle();
        return capped(mutateJson(bundleSeed, rng));
      },
      // A bundle that loads must also synthesize: synthesis trusts what validation let through.
      run: (x) => {
        const b = parseBundle(asText(x), 'bundle.json');
        return synthesize(b, { phones: PHONES_1S }, { model: models[runs++ % 3], seed: 1 });
      },
    },
    'study-api': studyApiTarget(),
  };
}

export const TARGET_NAMES = [
  'bvh',
  'csv',
  'textgrid',
  'wav',
  'bundle',
  'manifest',
  'phones',
  'study-api',
] as const;

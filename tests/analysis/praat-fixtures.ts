/**
 * Loading the parselmouth fixtures of tests/fixtures/praat (made by make_fixtures.py) and their
 * audio, and the agreement figures of algorithms.md 6.4.
 */
import { execFileSync } from 'node:child_process';
import { existsSync, readdirSync, readFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { decodeWav } from '../../src/formats/wav.ts';

export const FIXTURE_DIR = resolve(import.meta.dirname, '../fixtures/praat');
export const REPO_ROOT = resolve(import.meta.dirname, '../..');

export interface PraatFixture {
  name: string;
  note: string;
  fs: number;
  nSamples: number;
  x1: number;
  audio?: string;
  source?: { path: string; decoder: 'wav' | 'sox-f32' };
  /** Pitch range of the analysis; absent = Praat's default 75-600 Hz (the original fixtures). */
  range?: { floor: number; ceiling: number };
  pitch: { t1: number; dt: number; nFrames: number; f0: number[]; strength: number[] };
  intensity: { t1: number | null; dt: number; nFrames: number; db: number[] };
}

/** The praatPitch range parameters the fixture was made with. */
export function fixtureRange(fx: PraatFixture): { pitchFloor: number; pitchCeiling: number } {
  return { pitchFloor: fx.range?.floor ?? 75, pitchCeiling: fx.range?.ceiling ?? 600 };
}

export function fixtureNames(): string[] {
  return readdirSync(FIXTURE_DIR)
    .filter((f) => f.endsWith('.json'))
    .map((f) => f.slice(0, -5))
    .sort();
}

export function loadFixture(name: string): PraatFixture {
  return JSON.parse(readFileSync(join(FIXTURE_DIR, `${name}.json`), 'utf8')) as PraatFixture;
}

export function hasSox(): boolean {
  try {
    execFileSync('sox', ['--version'], { stdio: 'ignore' });
    return true;
  } catch {
    return false;
  }
}

/**
 * The mono samples the fixture analysed, or a reason why they are unavailable (real laughs live in
 * ../shared/real-laughs; Ogg needs sox, the decoder the fixture used).
 */
export function fixtureSamples(fx: PraatFixture): Float64Array | string {
  if (fx.audio !== undefined) {
    const a = decodeWav(readFileSync(join(FIXTURE_DIR, fx.audio)), fx.audio);
    return Float64Array.from(a.channels[0]);
  }
  if (fx.source === undefined) return 'fixture names no audio';
  const path = resolve(REPO_ROOT, fx.source.path);
  if (!existsSync(path))
    return `${fx.source.path} is absent (real laughs are read from ../shared/real-laughs)`;
  if (fx.source.decoder === 'wav') return Float64Array.from(decodeWav(readFileSync(path), path).channels[0]);
  if (!hasSox()) return 'sox is not installed (needed to decode the Ogg file the fixture was made from)';
  const raw = execFileSync('sox', [path, '-t', 'raw', '-e', 'floating-point', '-b', '32', '-L', '-'], {
    maxBuffer: 1 << 28,
  });
  const f = new Float32Array(raw.buffer, raw.byteOffset, raw.byteLength / 4);
  return Float64Array.from(f);
}

export interface Agreement {
  frames: number;
  voicedBoth: number;
  voicingAgreement: number;
  medianRelF0: number;
  p99RelF0: number;
  maxRelF0: number;
  maxDbDiff: number;
}

function quantile(sorted: number[], q: number): number {
  if (sorted.length === 0) return 0;
  const i = Math.min(sorted.length - 1, Math.max(0, Math.ceil(q * sorted.length) - 1));
  return sorted[i];
}

export function agreement(refF0: number[], f0: Float64Array, refDb: number[], db: Float64Array): Agreement {
  let agree = 0;
  const rel: number[] = [];
  for (let i = 0; i < refF0.length; i++) {
    const a = refF0[i] > 0;
    const b = f0[i] > 0;
    if (a === b) agree++;
    if (a && b) rel.push(Math.abs(f0[i] - refF0[i]) / refF0[i]);
  }
  rel.sort((p, q) => p - q);
  let maxDb = 0;
  for (let i = 0; i < refDb.length; i++) maxDb = Math.max(maxDb, Math.abs(refDb[i] - db[i]));
  return {
    frames: refF0.length,
    voicedBoth: rel.length,
    voicingAgreement: refF0.length === 0 ? 1 : agree / refF0.length,
    medianRelF0: quantile(rel, 0.5),
    p99RelF0: quantile(rel, 0.99),
    maxRelF0: rel.length ? rel[rel.length - 1] : 0,
    maxDbDiff: maxDb,
  };
}

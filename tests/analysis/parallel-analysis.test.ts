import { spawnSync } from 'node:child_process';
import { mkdirSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { type AudioAnalysis, analyseAudio } from '../../src/analysis/features.ts';
import {
  analyseAudioParallel,
  closeSharedPitchPools,
  sharedPitchPool,
} from '../../src/analysis/node/parallel-analysis.ts';
import { PitchWorkerPool } from '../../src/analysis/node/pitch-worker-pool.ts';
import { allocatePitchCandidates, DEFAULT_PITCH_PARAMS } from '../../src/analysis/praat-pitch.ts';
import { FormatError } from '../../src/core/errors.ts';
import type { AudioData } from '../../src/core/types.ts';
import { failUnreadable } from './fail-unreadable.ts';
import { fixtureSamples, loadFixture } from './praat-fixtures.ts';
import { harmonic, noise } from './signals.ts';

// analyseAudioParallel must give analyseAudio's result bit for bit (each frame's arithmetic is the
// same; only which thread does it changes), on 1, 2 and 3 threads.

/** The IEEE-754 bits of a number, so that -0 / 0 and NaN payloads would show. */
function bits(v: number): bigint {
  return new BigUint64Array(Float64Array.of(v).buffer)[0];
}

function sameArray(a: Float64Array, b: Float64Array): boolean {
  if (a.length !== b.length) return false;
  const ua = new BigUint64Array(a.buffer, a.byteOffset, a.length);
  const ub = new BigUint64Array(b.buffer, b.byteOffset, b.length);
  for (let i = 0; i < ua.length; i++) if (ua[i] !== ub[i]) return false;
  return true;
}

function expectSame(p: AudioAnalysis, s: AudioAnalysis): void {
  expect(p.sampleRate).toBe(s.sampleRate);
  expect(bits(p.duration)).toBe(bits(s.duration));
  for (const k of ['t1', 'dt', 'nFrames', 'ceiling'] as const)
    expect(bits(p.pitch[k])).toBe(bits(s.pitch[k]));
  for (const k of ['t1', 'dt', 'nFrames'] as const) expect(bits(p.intensity[k])).toBe(bits(s.intensity[k]));
  expect(sameArray(p.pitch.f0, s.pitch.f0)).toBe(true);
  expect(sameArray(p.pitch.strength, s.pitch.strength)).toBe(true);
  expect(sameArray(p.pitch.intensity, s.pitch.intensity)).toBe(true);
  expect(sameArray(p.intensity.db, s.intensity.db)).toBe(true);
  expect(p.features.fps).toBe(s.features.fps);
  expect(sameArray(p.features.pitchHz, s.features.pitchHz)).toBe(true);
  expect(sameArray(p.features.energyDb, s.features.energyDb)).toBe(true);
  // Plain arrays in the result, as analyseAudio gives.
  expect(p.pitch.intensity.buffer).toBeInstanceOf(ArrayBuffer);
}

function fixtureAudio(name: string): AudioData | string {
  const x = fixtureSamples(loadFixture(name));
  if (typeof x === 'string') return x;
  return { sampleRate: loadFixture(name).fs, channels: [Float32Array.from(x)] };
}

const mono = (fs: number, x: Float64Array): AudioData => ({
  sampleRate: fs,
  channels: [Float32Array.from(x)],
});

/** A harmonic call with a pause and a noise burst at rate fs. */
function callAndNoise(fs: number, seconds: number): Float64Array {
  const x = harmonic(fs, seconds, 310, 0.4, 0.03);
  const n = noise(x.length, 0.05, 7);
  for (let i = Math.floor(x.length * 0.4); i < Math.floor(x.length * 0.55); i++) x[i] = 0;
  for (let i = Math.floor(x.length * 0.7); i < x.length; i++) x[i] = 0.3 * x[i] + n[i];
  return x;
}

const cases: [string, () => AudioData | string][] = [
  ['real laugh (korymath, 44.1 kHz)', () => fixtureAudio('laugh_real_korymath_justforlaughs__example_audio')],
  ['real laugh (ss13 womanlaugh, Ogg)', () => fixtureAudio('laugh_real_ss13_tg__womanlaugh')],
  ['simulated episode (laugh_corpus_0)', () => fixtureAudio('laugh_corpus_0')],
  ['digital silence, 2 s', () => mono(44100, new Float64Array(88200))],
  ['short: 150 ms (one chunk)', () => mono(44100, callAndNoise(44100, 0.15))],
  ['very short: 60 ms (pitch frames, no intensity frame)', () => mono(44100, harmonic(44100, 0.06, 250))],
  ['very short: 30 ms (no frames at all)', () => mono(44100, harmonic(44100, 0.03, 250))],
  [
    'stereo, different channels',
    () => {
      const l = callAndNoise(48000, 1.5);
      const r = harmonic(48000, 1.5, 420, 0.3);
      return { sampleRate: 48000, channels: [Float32Array.from(l), Float32Array.from(r)] };
    },
  ],
  ['8 kHz', () => mono(8000, callAndNoise(8000, 2))],
  ['192 kHz', () => mono(192000, callAndNoise(192000, 0.6))],
];

describe('analyseAudioParallel = analyseAudio, bit for bit', () => {
  afterAll(async () => {
    await closeSharedPitchPools();
  });

  for (const [label, make] of cases) {
    const audio = make();
    if (typeof audio === 'string') {
      failUnreadable(label, audio);
      continue;
    }
    it(label, async () => {
      const single = analyseAudio(audio);
      for (const threads of [1, 2, 3]) {
        // minParallelSeconds 0: short sounds go through the parallel path too.
        expectSame(await analyseAudioParallel(audio, { threads, minParallelSeconds: 0 }), single);
      }
      // All pitch frames on the workers (this thread only computes the intensity).
      expectSame(
        await analyseAudioParallel(audio, { threads: 2, minParallelSeconds: 0, mainThreadWorks: false }),
        single,
      );
    });
  }

  it('other settings (floor, ceiling, fps, intensity) pass through alike', async () => {
    const audio = fixtureAudio('laugh_corpus_1');
    if (typeof audio === 'string') return;
    const opts = { fps: 100, pitchFloor: 90, pitchCeiling: 700, intensity: { minPitch: 80 } };
    const single = analyseAudio(audio, opts);
    expectSame(await analyseAudioParallel(audio, { ...opts, threads: 3, mainThreadWorks: false }), single);
  });

  it('concurrent calls on one pool each get their own result', async () => {
    const a = mono(44100, callAndNoise(44100, 1.5));
    const b = mono(16000, harmonic(16000, 2, 180, 0.3, 0.05));
    const [pa, pb] = await Promise.all([
      analyseAudioParallel(a, { threads: 3, mainThreadWorks: false }),
      analyseAudioParallel(b, { threads: 3, mainThreadWorks: false }),
    ]);
    expectSame(pa, analyseAudio(a));
    expectSame(pb, analyseAudio(b));
  });

  it('bad input: the same FormatError / RangeError as analyseAudio', async () => {
    const x = Float32Array.from(harmonic(44100, 2, 200));
    x[5000] = Number.NaN;
    const bad: AudioData = { sampleRate: 44100, channels: [x] };
    await expect(analyseAudioParallel(bad, { threads: 2, source: 'bad.wav' })).rejects.toThrow(FormatError);
    await expect(analyseAudioParallel(bad, { threads: 2, source: 'bad.wav' })).rejects.toThrow(/sample 5000/);
    await expect(analyseAudioParallel({ sampleRate: 4000, channels: [x] }, { threads: 2 })).rejects.toThrow(
      FormatError,
    );
    await expect(analyseAudioParallel(mono(44100, harmonic(44100, 2, 200)), { threads: 0 })).rejects.toThrow(
      RangeError,
    );
  });
});

describe('worker pool clean-up', () => {
  it('a pool closes: its workers terminate and it refuses jobs', async () => {
    const pool = new PitchWorkerPool(2);
    await pool.ready();
    const audio = mono(44100, callAndNoise(44100, 1.2));
    expectSame(await analyseAudioParallel(audio, { pool, mainThreadWorks: false }), analyseAudio(audio));
    await pool.close();
    expect(pool.usable).toBe(false);
    await expect(analyseAudioParallel(audio, { pool })).rejects.toThrow(/closed/);
    // The shared pool is made afresh after a close.
    await closeSharedPitchPools();
    expect(sharedPitchPool(1).usable).toBe(true);
    await closeSharedPitchPools();
  });

  it('a worker error rejects the call instead of hanging, and the pool is then given up', async () => {
    const pool = new PitchWorkerPool(1);
    const x = new Float64Array(new SharedArrayBuffer(8 * 4410));
    const job = {
      x,
      fs: 44100,
      // A pitch floor the worker's analyser refuses (RangeError in the worker).
      params: { ...DEFAULT_PITCH_PARAMS, pitchFloor: -1 },
      t1: 0.02,
      globalPeak: 1,
      candidates: allocatePitchCandidates(4, 15, (b) => new SharedArrayBuffer(b)),
      chunkFrames: 4,
      nChunks: 1,
      control: new Int32Array(new SharedArrayBuffer(8)),
    };
    await expect(
      pool.run(
        job,
        () => {},
        () => {},
      ),
    ).rejects.toThrow(/pitch worker: RangeError: pitch parameters/);
    expect(pool.usable).toBe(false);
    await pool.close();
  });

  it('a process that leaves the shared pool open still exits (idle workers are unref-ed)', () => {
    const dir = join(tmpdir(), 'laughmotion-parallel-test');
    mkdirSync(dir, { recursive: true });
    const script = join(dir, 'leave-pool-open.mts');
    const src = resolve(import.meta.dirname, '../../src/analysis');
    writeFileSync(
      script,
      `import { analyseAudioParallel } from ${JSON.stringify(`${src}/node/parallel-analysis.ts`)};
const n = 44100 * 2;
const x = new Float32Array(n);
for (let i = 0; i < n; i++) x[i] = 0.3 * Math.sin((2 * Math.PI * 220 * i) / 44100);
const a = await analyseAudioParallel({ sampleRate: 44100, channels: [x] }, { threads: 3 });
console.log('voiced', a.pitch.f0.filter((f) => f > 0).length, 'of', a.pitch.nFrames);
`,
    );
    const t0 = performance.now();
    const r = spawnSync(process.execPath, ['--import', 'tsx', script], {
      cwd: resolve(import.meta.dirname, '../..'),
      encoding: 'utf8',
      timeout: 45_000,
    });
    expect(r.error).toBeUndefined();
    expect(r.stderr).toBe('');
    expect(r.status).toBe(0);
    expect(r.stdout).toMatch(/^voiced (2[0-9]{2}) of 2[0-9]{2}\n$/);
    expect(performance.now() - t0).toBeLessThan(45_000);
  });
});

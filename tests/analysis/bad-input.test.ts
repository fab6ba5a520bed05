import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it, vi } from 'vitest';
import { analyseAudio, extractFeatures } from '../../src/analysis/features.ts';
import { readAudioFile } from '../../src/analysis/node/read-audio-file.ts';
import { praatIntensity } from '../../src/analysis/praat-intensity.ts';
import { praatPitch } from '../../src/analysis/praat-pitch.ts';
import { main } from '../../src/cli/analyze.ts';
import { FormatError } from '../../src/core/errors.ts';
import type { AudioData } from '../../src/core/types.ts';
import { encodeWav } from '../../src/formats/wav.ts';
import { harmonic, median, noise, voiced } from './signals.ts';
import { LAUGH_PITCH_CEILING, LAUGH_PITCH_FLOOR } from '../../src/analysis/laugh-pitch-range.ts';

const mono = (x: Float64Array, fs: number): AudioData => ({
  sampleRate: fs,
  channels: [Float32Array.from(x)],
});

describe('bad and extreme input', () => {
  it('silence: every frame unvoiced, energy at the -300 dB floor', () => {
    const f = extractFeatures(mono(new Float64Array(44100), 44100));
    expect(f.pitchHz.length).toBe(125);
    expect(voiced(f.pitchHz).length).toBe(0);
    expect(Array.from(f.energyDb).every((d) => d === -300)).toBe(true);
  });

  it('pure noise: (almost) no voiced frames, finite energy', () => {
    const fs = 44100;
    const f = extractFeatures(mono(noise(fs, 0.2, 5), fs));
    expect(voiced(f.pitchHz).length / f.pitchHz.length).toBeLessThan(0.05);
    // White noise of s.d. 0.2 Pa: 10 log10(0.04 / 4e-10) = 80 dB.
    expect(Math.abs(median(f.energyDb) - 80)).toBeLessThan(0.5);
  });

  it('clipping: a harmonic complex driven 5x into full scale keeps its pitch', () => {
    const fs = 48000;
    const x = harmonic(fs, 0.8, 200, 2.5).map((v) => Math.max(-1, Math.min(1, v)));
    const f = extractFeatures(mono(x, fs));
    expect(voiced(f.pitchHz).length).toBeGreaterThan(0.8 * f.pitchHz.length);
    expect(Math.abs(median(voiced(f.pitchHz)) - 200)).toBeLessThan(0.5);
  });

  it('DC offset: pitch and intensity are those of the signal without it (local means removed)', () => {
    const fs = 44100;
    const x = harmonic(fs, 0.6, 230, 0.4, 0.05);
    const y = x.map((v) => v + 0.5);
    const px = praatPitch(x, fs);
    const py = praatPitch(y, fs);
    let both = 0;
    for (let i = 0; i < px.nFrames; i++) {
      expect(px.f0[i] > 0).toBe(py.f0[i] > 0);
      if (px.f0[i] > 0 && py.f0[i] > 0) {
        both++;
        expect(Math.abs(px.f0[i] - py.f0[i]) / px.f0[i]).toBeLessThan(1e-6);
      }
    }
    expect(both).toBeGreaterThan(50);
    const ix = praatIntensity(x, fs);
    const iy = praatIntensity(y, fs);
    for (let i = 0; i < ix.nFrames; i++) expect(Math.abs(ix.db[i] - iy.db[i])).toBeLessThan(1e-6);
  });

  it('very short sounds give zero Praat frames or a clear result, never a crash', () => {
    const fs = 44100;
    for (const ms of [0, 0.02, 1, 10, 30, 39, 45, 63, 90]) {
      const n = Math.round((ms / 1000) * fs);
      const x = harmonic(fs, n / fs, 200);
      const a = analyseAudio(mono(x, fs));
      const nMotion = Math.round((n / fs) * 125);
      expect(a.features.pitchHz.length).toBe(nMotion);
      expect(a.features.energyDb.length).toBe(nMotion);
      expect(a.features.energyDb.every((d) => Number.isFinite(d))).toBe(true);
      if (ms < 40) expect(a.pitch.nFrames).toBe(0);
      if (ms < 64) expect(a.intensity.nFrames).toBe(0);
      if (ms >= 90) expect(a.intensity.nFrames).toBeGreaterThan(0);
      if (nMotion > 0 && ms < 64) {
        // The window clipped to the sound: ~75 dB for this signal.
        expect(median(a.features.energyDb)).toBeGreaterThan(60);
      }
    }
  });

  it('a 10-minute sound finishes with the expected frames (linear-time analysis)', () => {
    const fs = 16000;
    const seconds = 600;
    const x = new Float64Array(seconds * fs);
    const burst = harmonic(fs, 0.25, 180);
    for (let s = 0; s + burst.length <= x.length; s += fs) x.set(burst, s);
    const a = analyseAudio(mono(x, fs));
    expect(a.pitch.nFrames).toBe(Math.floor((seconds - 0.04) / 0.008) + 1);
    expect(a.intensity.nFrames).toBe(Math.floor((seconds - 0.064) / 0.008) + 1);
    expect(a.features.pitchHz.length).toBe(75000);
    const v = voiced(a.features.pitchHz).length / 75000;
    expect(v).toBeGreaterThan(0.15);
    expect(v).toBeLessThan(0.3);
  }, 120_000);

  it('NaN and infinite samples are a FormatError naming channel and sample', () => {
    const fs = 44100;
    const x = Float32Array.from(harmonic(fs, 0.2, 200));
    x[1234] = Number.NaN;
    expect(() => extractFeatures({ sampleRate: fs, channels: [x] }, { source: 'laugh.wav' })).toThrow(
      FormatError,
    );
    expect(() => extractFeatures({ sampleRate: fs, channels: [x] }, { source: 'laugh.wav' })).toThrow(
      /laugh\.wav: channel 0, sample 1234 .*expected a finite sample value, found NaN/,
    );
    const y = new Float32Array(1000);
    y[10] = Number.POSITIVE_INFINITY;
    expect(() => extractFeatures({ sampleRate: fs, channels: [new Float32Array(1000), y] })).toThrow(
      /channel 1, sample 10/,
    );
  });

  it('rates outside 8-192 kHz, no channels and ragged channels are FormatErrors', () => {
    const x = new Float32Array(4000);
    expect(() => extractFeatures({ sampleRate: 4000, channels: [x] })).toThrow(
      /sampleRate: expected a sampling rate/,
    );
    expect(() => extractFeatures({ sampleRate: 384000, channels: [x] })).toThrow(FormatError);
    expect(() => extractFeatures({ sampleRate: 44100, channels: [] })).toThrow(/at least one channel/);
    expect(() => extractFeatures({ sampleRate: 44100, channels: [x, new Float32Array(10)] })).toThrow(
      /channel 1/,
    );
  });
});

describe('analyze CLI on files', () => {
  let dir = '';
  const errors: string[] = [];
  const logs: string[] = [];
  const warnings: string[] = [];
  beforeAll(() => {
    dir = mkdtempSync(join(tmpdir(), 'laughmotion-analyze-'));
    vi.spyOn(console, 'error').mockImplementation((...a: unknown[]) => void errors.push(a.join(' ')));
    vi.spyOn(console, 'log').mockImplementation((...a: unknown[]) => void logs.push(a.join(' ')));
    vi.spyOn(console, 'warn').mockImplementation((...a: unknown[]) => void warnings.push(a.join(' ')));
  });
  afterAll(() => vi.restoreAllMocks());

  it('rejects files that are not audio with a clear error', async () => {
    const text = join(dir, 'notes.wav');
    writeFileSync(text, 'this is not a WAV file at all\n');
    const empty = join(dir, 'empty.ogg');
    writeFileSync(empty, '');
    const truncated = join(dir, 'truncated.wav');
    const wav = encodeWav(mono(harmonic(16000, 0.2, 200), 16000));
    writeFileSync(truncated, wav.subarray(0, 30));
    for (const f of [text, empty, truncated, join(dir, 'missing.wav'), dir]) {
      errors.length = 0;
      expect(await main([f])).toBe(1);
      expect(errors.join('\n')).toMatch(/^error: .*expected/);
      expect(() => readAudioFile(f)).toThrow(FormatError);
    }
  });

  it('analyses a WAV and writes the tracks with frame times', async () => {
    const wavPath = join(dir, 'ha.wav');
    writeFileSync(wavPath, encodeWav(mono(harmonic(22050, 0.5, 250), 22050), { bitDepth: 16 }));
    const out = join(dir, 'ha.json');
    logs.length = 0;
    expect(await main([wavPath, '--out', out])).toBe(0);
    expect(logs.join('\n')).toMatch(/median pitch\s+250\.\d Hz/);
    const { readFileSync } = await import('node:fs');
    const j = JSON.parse(readFileSync(out, 'utf8'));
    expect(j.motionGrid.time.length).toBe(j.motionGrid.pitchHz.length);
    expect(j.motionGrid.time[1]).toBeCloseTo(0.008, 12);
    expect(j.praat.pitch.time[0]).toBe(j.praat.pitch.t1);
    // The settings really used (the laugh range), and the phones with their confidence.
    expect(j.praat.settings.pitch.pitchFloor).toBe(LAUGH_PITCH_FLOOR);
    expect(j.praat.settings.pitch.pitchCeiling).toBe(LAUGH_PITCH_CEILING);
    expect(j.praat.settings.intensity.minPitch).toBe(100);
    expect(j.transcription.phones.length).toBeGreaterThan(0);
    for (const p of j.transcription.phones) {
      expect(p.confidence).toBeGreaterThanOrEqual(0);
      expect(p.confidence).toBeLessThanOrEqual(1);
      expect(Object.keys(p.posterior).length).toBe(12);
    }
    expect(logs.join('\n')).toMatch(/confidence\s+mean/);
    expect(await main([wavPath, '--out', join(dir, 'x.csv')])).toBe(2);
  });

  it('warns, without failing, about float samples far beyond full scale', async () => {
    const loud = join(dir, 'loud.wav');
    const x = harmonic(16000, 0.3, 220);
    for (let i = 0; i < x.length; i++) x[i] *= 50;
    writeFileSync(loud, encodeWav(mono(x, 16000), { bitDepth: '32f' }));
    warnings.length = 0;
    expect(await main([loud])).toBe(0);
    expect(warnings.join('\n')).toMatch(/^warning: .*loud\.wav/);
  });
});

/**
 * The block-streamed analysis (long files read from disk) gives analyseAudio's result bit for bit:
 * laugh-like sounds (voiced bursts with pitch glides, breathy noise, silences) in several WAV formats,
 * pushed in blocks of many sizes; the same warnings and the same FormatError on a bad sample.
 */
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { BlockAnalysis, GlobalPeakScan } from '../../src/analysis/block-analysis.ts';
import { analyseAudio, mixToMono64 } from '../../src/analysis/features.ts';
import { analyseWavFile, wavBlockInfo } from '../../src/analysis/node/analyse-wav-file.ts';
import { globalPeakOf } from '../../src/analysis/praat-pitch.ts';
import { Rng } from '../../src/core/prng.ts';
import type { AudioData } from '../../src/core/types.ts';
import { audioWarnings, decodeWav, encodeWav, type WavBitDepth } from '../../src/formats/wav.ts';
import { harmonic, noise } from './signals.ts';

const dir = mkdtempSync(path.join(os.tmpdir(), 'lm-blocks-'));
afterAll(() => rmSync(dir, { recursive: true, force: true }));

/** Bursts of voiced "ha" with gliding pitch, breath noise between, silence at the ends. */
function laugh(fs: number, seconds: number, seed: number): Float64Array {
  const rng = new Rng(`block-laugh:${seed}`);
  const x = new Float64Array(Math.round(seconds * fs));
  for (let t = 0.3; t < seconds - 0.5; t += 0.18 + 0.1 * rng.next()) {
    const len = 0.08 + 0.06 * rng.next();
    const h = harmonic(fs, len, 180 + 250 * rng.next(), 0.3 + 0.5 * rng.next(), 0.05);
    const at = Math.round(t * fs);
    for (let i = 0; i < h.length && at + i < x.length; i++)
      x[at + i] += h[i] * Math.sin((Math.PI * i) / h.length);
  }
  const breath = noise(x.length, 0.01, seed);
  for (let i = Math.round(0.2 * fs); i < x.length - Math.round(0.3 * fs); i++) x[i] += breath[i];
  return x;
}

function writeWav(name: string, audio: AudioData, bitDepth: WavBitDepth): string {
  const file = path.join(dir, name);
  writeFileSync(file, encodeWav(audio, { bitDepth }));
  return file;
}

function same(a: object, b: object) {
  const { mono: _m1, ...x } = a as { mono: unknown };
  const { mono: _m2, ...y } = b as { mono: unknown };
  expect(x).toEqual(y);
}

describe('block-streamed analysis = analyseAudio, bit for bit', () => {
  // Long enough for two read blocks (65,536 samples) at 16 and 22.05 kHz.
  const cases: [string, number, number, WavBitDepth, number][] = [
    ['mono 16 kHz 16-bit', 16000, 1, 16, 4.5],
    ['stereo 22.05 kHz 24-bit', 22050, 2, 24, 3.3],
    ['3 channels 8 kHz float', 8000, 3, '32f', 2],
  ];
  for (const [label, fs, nch, depth, seconds] of cases)
    it(label, () => {
      const base = laugh(fs, seconds, nch);
      const channels = Array.from({ length: nch }, (_, c) =>
        Float32Array.from(base, (v, i) => v * (1 - 0.2 * c) + 0.001 * Math.sin(i * (c + 1))),
      );
      const file = writeWav(`${label.replace(/\W+/g, '-')}.wav`, { sampleRate: fs, channels }, depth);
      const decoded = decodeWav(new Uint8Array(readFileSync(file)), file);
      const whole = analyseAudio(decoded, { source: file });
      const info = wavBlockInfo(file);
      expect(info).not.toBeNull();
      const streamed = analyseWavFile(file, info!, { source: file, keepMono: true });
      same(streamed.analysis, whole);
      expect(streamed.analysis.mono).toEqual(whole.mono);
      const lean = analyseWavFile(file, info!, { source: file, keepMono: false });
      same(lean.analysis, whole);
      expect(lean.analysis.mono).toBeNull();
      expect(whole.features.pitchHz.some((f) => f > 0)).toBe(true);
    });

  it('any block split gives the same frames (blocks of 1..50,000 samples)', () => {
    const fs = 11025;
    const x = laugh(fs, 3.1, 9);
    const whole = analyseAudio({ sampleRate: fs, channels: [Float32Array.from(x)] });
    const mono = mixToMono64({ sampleRate: fs, channels: [Float32Array.from(x)] });
    const rng = new Rng('block-splits');
    for (let trial = 0; trial < 4; trial++) {
      const peak = new GlobalPeakScan(mono.length);
      const blocks: Float64Array[] = [];
      for (let i = 0; i < mono.length; ) {
        const n = Math.min(mono.length - i, 1 + rng.int(trial === 0 ? 8 : 50_000));
        blocks.push(mono.subarray(i, i + n));
        i += n;
      }
      for (const b of blocks) peak.addToMean(b);
      for (const b of blocks) peak.addToPeak(b);
      expect(peak.peak).toBe(globalPeakOf(mono));
      const a = new BlockAnalysis(fs, mono.length, peak.peak);
      for (const b of blocks) a.push(b);
      same(a.finish(null), whole);
    }
  });

  it('the same warnings and the same FormatError as the whole-file path', () => {
    const fs = 16000;
    const x = laugh(fs, 2, 4);
    const inverted = {
      sampleRate: fs,
      channels: [Float32Array.from(x, (v) => 3 * v), Float32Array.from(x, (v) => -3 * v)],
    };
    const file = writeWav('inverted.wav', inverted, '32f');
    const whole = audioWarnings(decodeWav(new Uint8Array(readFileSync(file)), file), file);
    expect(whole.length).toBe(3); // both channels beyond full scale, and they cancel
    const got: string[] = [];
    analyseWavFile(file, wavBlockInfo(file)!, { keepMono: false, onWarning: (w) => got.push(w) });
    expect(got).toEqual(whole);
    const bad = { sampleRate: fs, channels: [Float32Array.from(x), Float32Array.from(x)] };
    bad.channels[1][5000] = Number.NaN;
    bad.channels[0][20000] = Number.POSITIVE_INFINITY;
    const badFile = writeWav('nan.wav', bad, '32f');
    const expected = (() => {
      try {
        analyseAudio(decodeWav(new Uint8Array(readFileSync(badFile)), badFile), { source: badFile });
      } catch (e) {
        return (e as Error).message;
      }
      return 'no error';
    })();
    expect(expected).toContain('channel 0, sample 20000');
    expect(() =>
      analyseWavFile(badFile, wavBlockInfo(badFile)!, { source: badFile, keepMono: false }),
    ).toThrow(expected);
  });
});

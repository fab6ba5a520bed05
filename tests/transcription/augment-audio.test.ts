/**
 * Audio augmentation: seeded and deterministic, and each step does what it says (measured on the
 * output, against values computed independently here).
 */
import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import type { AudioData } from '../../src/core/types.ts';
import {
  activePower,
  addNoise,
  applyGain,
  augmentAudio,
  butterworth,
  clip,
  colouredNoise,
  resampleAudio,
  schroederReverb,
} from '../../src/transcription/augment-audio.ts';

const fs = 16000;
const tone = (f: number, seconds: number, rate = fs, amp = 0.5) =>
  Float32Array.from(
    { length: Math.round(seconds * rate) },
    (_, i) => amp * Math.sin((2 * Math.PI * f * i) / rate),
  );
const ms = (x: Float32Array, from = 0, to = x.length) => {
  let s = 0;
  for (let i = from; i < to; i++) s += x[i] * x[i];
  return s / (to - from);
};
const db = (p: number) => 10 * Math.log10(p);

describe('audio augmentation', () => {
  it('the same seed gives the same samples, another seed another condition', () => {
    const audio: AudioData = { sampleRate: 44100, channels: [tone(300, 0.5, 44100)] };
    const a = augmentAudio(audio, new Rng(7));
    const b = augmentAudio(audio, new Rng(7));
    const c = augmentAudio(audio, new Rng(8));
    expect(a.chain).toEqual(b.chain);
    expect(a.audio.sampleRate).toBe(b.audio.sampleRate);
    expect(Buffer.from(a.audio.channels[0].buffer).equals(Buffer.from(b.audio.channels[0].buffer))).toBe(
      true,
    );
    const same =
      a.audio.channels[0].length === c.audio.channels[0].length &&
      Buffer.from(a.audio.channels[0].buffer).equals(Buffer.from(c.audio.channels[0].buffer));
    expect(same).toBe(false);
    // The input is not modified.
    expect(audio.channels[0][100]).toBeCloseTo(0.5 * Math.sin((2 * Math.PI * 300 * 100) / 44100), 6);
  });

  it('over many seeds: gains within +-20 dB, every step used, output finite and mono', () => {
    const audio: AudioData = { sampleRate: 44100, channels: [tone(300, 0.3, 44100), tone(300, 0.3, 44100)] };
    const seen = new Set<string>();
    for (let s = 0; s < 60; s++) {
      const r = augmentAudio(audio, new Rng(s));
      expect(r.audio.channels.length).toBe(1);
      expect(r.audio.channels[0].every(Number.isFinite)).toBe(true);
      const g = r.chain.find((c) => c.startsWith('gain'));
      expect(Math.abs(Number(g?.split(' ')[1]))).toBeLessThanOrEqual(20);
      for (const c of r.chain) seen.add(c.split(' ')[0]);
    }
    for (const step of [
      'reverb',
      'telephone',
      'low-pass',
      'high-pass',
      'white',
      'pink',
      'brown',
      'resample',
      'gain',
      'clipped',
      'dc',
    ])
      expect(seen.has(step)).toBe(true);
  });

  it('gain scales the mean square by 10^(dB/10)', () => {
    const x = tone(200, 0.2);
    expect(db(ms(applyGain(x, -13)) / ms(x))).toBeCloseTo(-13, 6);
  });

  it('noise is added at the requested SNR against the active power, for each colour', () => {
    // A tone in the first half, silence in the second: the active power is the tone's (0.125).
    const x = new Float32Array(fs * 2);
    x.set(tone(250, 1));
    expect(activePower(x, fs)).toBeCloseTo(0.125, 3);
    for (const colour of ['white', 'pink', 'brown'] as const) {
      const y = addNoise(x, fs, 20, colour, new Rng(3));
      const noisePower = ms(y, fs, 2 * fs); // the silent half holds only noise
      expect(db(0.125 / noisePower)).toBeGreaterThan(18.5);
      expect(db(0.125 / noisePower)).toBeLessThan(21.5);
    }
    const w = colouredNoise(20000, 'pink', new Rng(1));
    expect(ms(w)).toBeCloseTo(1, 6);
  });

  it('low- and high-pass filters match the bilinear Butterworth response', () => {
    // Two cascaded Butterworth biquads: |H|^2 = (1 / (1 + W^4))^2, with the bilinear-warped
    // frequency ratio W = tan(pi f / fs) / tan(pi fc / fs) (its inverse for a high-pass).
    const expected = (f: number, fc: number, type: 'lowpass' | 'highpass', order: 2 | 4) => {
      const r = Math.tan((Math.PI * f) / fs) / Math.tan((Math.PI * fc) / fs);
      const w = type === 'lowpass' ? r : 1 / r;
      return -(order / 2) * 10 * Math.log10(1 + w ** 4);
    };
    const cases: [number, number, 'lowpass' | 'highpass', 2 | 4][] = [
      [500, 3400, 'lowpass', 4],
      [5000, 3400, 'lowpass', 4],
      [6800, 3400, 'lowpass', 4],
      [150, 300, 'highpass', 4],
      [1000, 300, 'highpass', 4],
      [100, 300, 'highpass', 2],
    ];
    for (const [f, fc, type, order] of cases) {
      const y = butterworth(tone(f, 0.5), fs, fc, type, order);
      const n = y.length;
      expect(db(ms(y, n / 2, n) / 0.125)).toBeCloseTo(expected(f, fc, type, order), 0);
    }
  });

  it('reverb: an impulse decays by about 60 dB per rt60, mixed at the requested direct-to-reverberant ratio', () => {
    const x = new Float32Array(fs * 2);
    x[0] = 1;
    const rt60 = 0.5;
    const y = schroederReverb(x, fs, rt60, 6, new Rng(2));
    const tail = y.slice(1);
    // Energy of 50 ms windows at 0.2 s and at 0.2 + rt60 s.
    const w = 0.05 * fs;
    const e1 = ms(tail, 0.2 * fs, 0.2 * fs + w);
    const e2 = ms(tail, (0.2 + rt60) * fs, (0.2 + rt60) * fs + w);
    expect(db(e1 / e2)).toBeGreaterThan(45);
    expect(db(e1 / e2)).toBeLessThan(75);
    let wet = 0;
    for (let i = 0; i < y.length; i++) wet += (y[i] - x[i]) ** 2;
    expect(db(1 / wet)).toBeCloseTo(6, 0);
  });

  it('resampling keeps the duration and a tone below the new Nyquist', () => {
    const x = tone(440, 1, 44100);
    const y = resampleAudio(x, 44100, 16000);
    expect(y.length).toBe(16000);
    // Correlation with the ideal 16 kHz tone.
    const ref = tone(440, 1, 16000);
    let num = 0;
    for (let i = 2000; i < 16000; i++) num += y[i] * ref[i];
    expect(num / Math.sqrt(ms(y, 2000, 16000) * ms(ref, 2000, 16000) * 14000 ** 2)).toBeGreaterThan(0.95);
    // A 12 kHz tone cannot survive at 16 kHz: the anti-alias filter removes it.
    const hi = resampleAudio(tone(12000, 1, 44100), 44100, 16000);
    expect(db(ms(hi, 2000, 16000) / 0.125)).toBeLessThan(-30);
  });

  it('clip limits the samples', () => {
    expect(Array.from(clip(Float32Array.from([-2, -0.5, 0.5, 3]), 1))).toEqual([-1, -0.5, 0.5, 1]);
  });
});

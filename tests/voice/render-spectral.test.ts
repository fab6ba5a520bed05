import { describe, expect, it } from 'vitest';
import { realFft } from '../../src/analysis/fft.ts';
import { Rng } from '../../src/core/prng.ts';
import { generateFamilyEpisode } from '../../src/corpus/simulator/generate.ts';
import { defaultParams } from '../../src/corpus/simulator/params.ts';
import {
  familyById,
  SPECTRAL_SUFFIX,
  SPECTRAL_TRAIT_RANGES,
  withSpectral,
} from '../../src/corpus/simulator/voice-families.ts';
import { DEFAULT_SPECTRAL_TRAITS, renderSpectral } from '../../src/voice/render-spectral.ts';
import { DEFAULT_VOICE, renderVoice, type VoiceScore } from '../../src/voice/index.ts';
import { SCORE as BASE, medianPitch, rms } from './scores.ts';

/** The cascade tests' score with an inhaled `ne` before the last silence: sil, h, a, h, e, ne, sil. */
const SCORE: VoiceScore = {
  duration: 1.4,
  phones: [
    ...BASE.phones.slice(0, 5),
    { label: 'ne', start: 1.0, end: 1.2, loudness: 0.6, airflow: 'inhale', f0: [0, 0, 0] },
    { label: 'sil', start: 1.2, end: 1.4, loudness: 0, airflow: 'none', f0: [0, 0, 0] },
  ],
};

/** Power spectrum (dB) of 4096 samples from t0 (Hann window), and its bin width. */
function spectrumDb(x: Float32Array, fs: number, t0: number): { db: Float64Array; hz: number } {
  const n = 4096;
  const frame = new Float64Array(n);
  const i0 = Math.round(t0 * fs);
  for (let i = 0; i < n; i++) frame[i] = x[i0 + i] * (0.5 - 0.5 * Math.cos((2 * Math.PI * i) / n));
  const p = new Float64Array(n / 2 + 1);
  realFft(n).power(frame, p);
  return { db: p.map((v) => 10 * Math.log10(v + 1e-30)), hz: fs / n };
}

/** Level (dB) of the strongest bin within 3 bins of f. */
const peakAt = (s: { db: Float64Array; hz: number }, f: number) => {
  const j = Math.round(f / s.hz);
  let m = Number.NEGATIVE_INFINITY;
  for (let k = j - 3; k <= j + 3; k++) m = Math.max(m, s.db[k]);
  return m;
};

describe('renderSpectral (spectral modelling synthesis)', () => {
  it('is deterministic for a seed and follows the score: harmonics of F0, noise where h and ne are, floor in silence', () => {
    const a = renderSpectral(SCORE, DEFAULT_VOICE, new Rng(3));
    const b = renderSpectral(SCORE, DEFAULT_VOICE, new Rng(3));
    const c = renderSpectral(SCORE, DEFAULT_VOICE, new Rng(4));
    const fs = a.sampleRate;
    expect(a.samples.length).toBe(Math.round(1.4 * fs));
    expect(Buffer.from(a.samples.buffer).equals(Buffer.from(b.samples.buffer))).toBe(true);
    expect(Buffer.from(a.samples.buffer).equals(Buffer.from(c.samples.buffer))).toBe(false);
    const vowel = rms(a.samples, 0.35 * fs, 0.55 * fs);
    const h = rms(a.samples, 0.22 * fs, 0.28 * fs);
    const ne = rms(a.samples, 1.05 * fs, 1.15 * fs);
    const sil = rms(a.samples, 0.05 * fs, 0.15 * fs);
    // A vowel of loudness 0.8 at least 6 dB over an h of 0.7 (the cascade puts it about 10 dB over).
    expect(vowel).toBeGreaterThan(2 * h);
    expect(h).toBeGreaterThan(10 * sil);
    expect(ne).toBeGreaterThan(10 * sil);
    // Praat's pitch finds the score's F0 in the vowel; the reported F0 frames are the generated F0.
    const f0 = medianPitch(a.samples, fs, 0.35, 0.55);
    expect(f0).toBeGreaterThan(220 * 0.97);
    expect(f0).toBeLessThan(220 * 1.03);
    expect(a.f0Frames[Math.round(0.45 * 125)]).toBeCloseTo(220, 6);
    expect(a.f0Frames[Math.round(0.1 * 125)]).toBe(0);
    // The vowel is a line spectrum: a harmonic stands well above the valley between two harmonics.
    const s = spectrumDb(a.samples, fs, 0.35);
    expect(peakAt(s, 660) - s.db[Math.round(770 / s.hz)]).toBeGreaterThan(20);
  });

  it('shapes the voice by its traits: a first-harmonic boost and a steeper roll-off move the levels by about their dB', () => {
    const base = renderSpectral(SCORE, DEFAULT_VOICE, new Rng(1), DEFAULT_SPECTRAL_TRAITS);
    const boosted = renderSpectral(SCORE, DEFAULT_VOICE, new Rng(1), {
      ...DEFAULT_SPECTRAL_TRAITS,
      h1BoostDb: 12,
    });
    const steep = renderSpectral(SCORE, DEFAULT_VOICE, new Rng(1), {
      ...DEFAULT_SPECTRAL_TRAITS,
      tiltDbPerOct: 18,
    });
    const fs = base.sampleRate;
    const sb = spectrumDb(base.samples, fs, 0.35);
    const s1 = spectrumDb(boosted.samples, fs, 0.35);
    const s2 = spectrumDb(steep.samples, fs, 0.35);
    // H1 (220 Hz) up by the boost, H4 (880 Hz) unchanged.
    expect(peakAt(s1, 220) - peakAt(sb, 220)).toBeGreaterThan(10);
    expect(peakAt(s1, 220) - peakAt(sb, 220)).toBeLessThan(14);
    expect(Math.abs(peakAt(s1, 880) - peakAt(sb, 880))).toBeLessThan(1);
    // 6 dB/oct steeper: H4 (two octaves up) about 12 dB lower, H1 unchanged.
    expect(peakAt(sb, 880) - peakAt(s2, 880)).toBeGreaterThan(10);
    expect(peakAt(sb, 880) - peakAt(s2, 880)).toBeLessThan(14);
    expect(Math.abs(peakAt(s2, 220) - peakAt(sb, 220))).toBeLessThan(1);
  });

  it('is another synthesizer than the cascade for the same score, at about its levels', () => {
    const cascade = renderVoice(SCORE, DEFAULT_VOICE, new Rng(1));
    const spectral = renderSpectral(SCORE, DEFAULT_VOICE, new Rng(1));
    const fs = cascade.sampleRate;
    for (const [t0, t1] of [
      [0.35, 0.55],
      [0.22, 0.28],
    ]) {
      const db =
        20 * Math.log10(rms(spectral.samples, t0 * fs, t1 * fs) / rms(cascade.samples, t0 * fs, t1 * fs));
      expect(Math.abs(db)).toBeLessThan(8);
    }
    // Not the same waveform: the correlation of the two vowels is weak.
    let sxy = 0;
    let sxx = 0;
    let syy = 0;
    for (let i = Math.round(0.35 * fs); i < Math.round(0.55 * fs); i++) {
      sxy += cascade.samples[i] * spectral.samples[i];
      sxx += cascade.samples[i] ** 2;
      syy += spectral.samples[i] ** 2;
    }
    expect(Math.abs(sxy / Math.sqrt(sxx * syy))).toBeLessThan(0.5);
  });

  it('voices a family episode when the family is rendered spectrally, each speaker with traits in range', () => {
    const params = defaultParams(1);
    const fam = withSpectral(familyById('men'));
    expect(fam.id).toBe(`men${SPECTRAL_SUFFIX}`);
    const { episode, member } = generateFamilyEpisode(params, fam, 0);
    expect(episode.subject).toBe('men-sms');
    const t = member.spectral!;
    expect(t.tiltDbPerOct).toBeGreaterThanOrEqual(SPECTRAL_TRAIT_RANGES.tiltDbPerOct[0]);
    expect(t.tiltDbPerOct).toBeLessThanOrEqual(SPECTRAL_TRAIT_RANGES.tiltDbPerOct[1]);
    expect(t.h1BoostDb).toBeLessThanOrEqual(SPECTRAL_TRAIT_RANGES.h1BoostDb[1]);
    const x = episode.audio.channels[0];
    expect(x.length).toBeGreaterThan(episode.audio.sampleRate);
    expect(x.every(Number.isFinite)).toBe(true);
    // The cascade family draws no traits.
    expect(generateFamilyEpisode(params, familyById('men'), 0).member.spectral).toBeUndefined();
  });
});

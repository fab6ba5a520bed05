import { describe, expect, it } from 'vitest';
import {
  analyseAudio,
  dbToGrid,
  extractFeatures,
  mixToMono,
  pitchToGrid,
} from '../../src/analysis/features.ts';
import { praatPitch } from '../../src/analysis/praat-pitch.ts';
import type { AudioData } from '../../src/core/types.ts';
import { fixtureSamples, loadFixture } from './praat-fixtures.ts';
import { harmonic, median, voiced } from './signals.ts';

const mono = (x: Float64Array, fs: number): AudioData => ({
  sampleRate: fs,
  channels: [Float32Array.from(x)],
});

describe('alignment to the motion grid (algorithms.md 6.4)', () => {
  it('interpolates F0 within voiced runs only, nearest frame at boundaries, unvoiced outside', () => {
    // Praat grid t1 = 0.021, dt = 0.008: motion time k / 125 lies at u = k - 2.625 frames.
    const f0 = Float64Array.from([100, 110, 0, 120, 130, 140]);
    const track = { t1: 0.021, dt: 0.008, nFrames: 6, f0, strength: f0, intensity: f0, ceiling: 600 };
    const g = pitchToGrid(track, 10, 125);
    const want = [0, 0, 0, 103.75, 110, 0, 123.75, 133.75, 0, 0];
    for (let k = 0; k < 10; k++) expect(g[k]).toBeCloseTo(want[k], 9);
  });

  it('interpolates dB linearly and extends the edge values', () => {
    const db = Float64Array.from([40, 50, 60]);
    const g = dbToGrid({ t1: 0.033, dt: 0.008, nFrames: 3, db }, 9, 125);
    // u = k - 4.125
    const want = [40, 40, 40, 40, 40, 48.75, 58.75, 60, 60];
    for (let k = 0; k < 9; k++) expect(g[k]).toBeCloseTo(want[k], 9);
  });

  it('maps a real laugh: motion frames agree with the Praat-grid track they interpolate', () => {
    const fx = loadFixture('speech_48k');
    const x = fixtureSamples(fx) as Float64Array;
    const a = analyseAudio(mono(x, fx.fs));
    const { pitch, features } = a;
    expect(features.fps).toBe(125);
    expect(features.pitchHz.length).toBe(Math.round((x.length / fx.fs) * 125));
    // dt = 1/125 equals the motion step, so every motion frame sits at the same fraction between
    // two Praat frames; where both are voiced, the value lies between them.
    let checked = 0;
    for (let k = 0; k < features.pitchHz.length; k++) {
      const u = (k / 125 - pitch.t1) / pitch.dt;
      const i = Math.floor(u);
      if (i < 0 || i + 1 >= pitch.nFrames) {
        if (u < -1e-9 || u > pitch.nFrames - 1 + 1e-9) expect(features.pitchHz[k]).toBe(0);
        continue;
      }
      const p = pitch.f0[i];
      const q = pitch.f0[i + 1];
      if (p > 0 && q > 0) {
        expect(features.pitchHz[k]).toBeGreaterThanOrEqual(Math.min(p, q) - 1e-9);
        expect(features.pitchHz[k]).toBeLessThanOrEqual(Math.max(p, q) + 1e-9);
        checked++;
      }
      if (p === 0 && q === 0) expect(features.pitchHz[k]).toBe(0);
    }
    expect(checked).toBeGreaterThan(150);
    // The Praat-grid pitch inside analyseAudio is the fixture's (parselmouth) track.
    for (let i = 0; i < pitch.nFrames; i++) expect(pitch.f0[i] > 0).toBe(fx.pitch.f0[i] > 0);
  });
});

describe('extractFeatures inputs', () => {
  it('mixes stereo by averaging the channels', () => {
    const fs = 44100;
    const s = harmonic(fs, 0.6, 210);
    const left = Float32Array.from(s);
    const stereo: AudioData = { sampleRate: fs, channels: [left, new Float32Array(left.length)] };
    const m = mixToMono(stereo);
    for (let i = 0; i < 1000; i += 97) expect(m[i]).toBeCloseTo(left[i] / 2, 7);
    const fS = extractFeatures(stereo);
    const fM = extractFeatures(
      mono(
        Float64Array.from(left, (v) => v / 2),
        fs,
      ),
    );
    expect(Array.from(fS.pitchHz)).toEqual(Array.from(fM.pitchHz));
    for (let k = 0; k < fS.energyDb.length; k++) expect(fS.energyDb[k]).toBeCloseTo(fM.energyDb[k], 9);
    // Identical channels give the mono result.
    const same = extractFeatures({ sampleRate: fs, channels: [left, left] });
    expect(Array.from(same.pitchHz)).toEqual(
      Array.from(extractFeatures(mono(Float64Array.from(left), fs)).pitchHz),
    );
  });

  for (const fs of [8000, 11025, 22050, 32000, 44100, 48000, 96000, 192000]) {
    it(`finds the pitch of a 200 Hz harmonic complex at ${fs} Hz`, () => {
      const f = extractFeatures(mono(harmonic(fs, 0.5, 200), fs));
      const v = voiced(f.pitchHz);
      expect(v.length).toBeGreaterThan(0.8 * f.pitchHz.length);
      expect(Math.abs(median(v) - 200)).toBeLessThan(0.5);
      // RMS about 0.2 Pa -> 10 log10(0.04 / 4e-10) = 80 dB.
      expect(median(f.energyDb)).toBeGreaterThan(75);
      expect(median(f.energyDb)).toBeLessThan(85);
    });
  }

  it('matches the Praat-grid pitch when the motion grid coincides with it', () => {
    // With 0.5 s at 44.1 kHz, t1 differs from k/125 by a constant offset; check the F0 range only.
    const fs = 44100;
    const x = harmonic(fs, 0.5, 300, 0.5, 0.05);
    const p = praatPitch(x, fs);
    const f = extractFeatures(mono(x, fs));
    const pv = voiced(p.f0);
    const fv = voiced(f.pitchHz);
    expect(Math.min(...fv)).toBeGreaterThanOrEqual(Math.min(...pv) - 1e-9);
    expect(Math.max(...fv)).toBeLessThanOrEqual(Math.max(...pv) + 1e-9);
  });
});

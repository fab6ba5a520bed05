import { describe, expect, it } from 'vitest';
import { analyseAudio, dbToGrid, extractFeatures, pitchToGrid } from '../../src/analysis/features.ts';
import { LAUGH_PITCH_CEILING, LAUGH_PITCH_FLOOR } from '../../src/analysis/laugh-pitch-range.ts';
import type { PitchTrack } from '../../src/analysis/praat-pitch.ts';
import type { AudioData } from '../../src/core/types.ts';
import { failUnreadable } from './fail-unreadable.ts';
import { agreement, fixtureNames, fixtureSamples, loadFixture } from './praat-fixtures.ts';

// The product's analysis (extractFeatures / analyseAudio with their default laughter range) against
// parselmouth at the same range (tests/fixtures/praat/laugh_*, make_fixtures.py --set laugh), at the
// bars of algorithms.md 6.4: same frames and times, voicing >= 99.5 %, median relative F0 error < 1e-6, dB
// within 1e-3; on the Praat grid and, through the same interpolation, on the 125 fps motion grid.
describe('laughter range 75-1000 Hz: extractFeatures vs parselmouth', () => {
  const names = fixtureNames().filter((n) => n.startsWith('laugh_'));
  it('has the laughter-range fixtures: real laughs, simulated episodes, high synthetic calls', () => {
    expect(names.filter((n) => n.startsWith('laugh_real_')).length).toBe(4);
    expect(names.filter((n) => n.startsWith('laugh_corpus_')).length).toBeGreaterThanOrEqual(2);
    expect(names).toContain('laugh_glide_44k');
    for (const n of names) {
      const fx = loadFixture(n);
      expect(fx.range).toEqual({ floor: LAUGH_PITCH_FLOOR, ceiling: LAUGH_PITCH_CEILING });
    }
  });

  it('the 700-950 Hz glide is voiced at 1000 Hz, where Praat frames are above the old 600 Hz ceiling', () => {
    const fx = loadFixture('laugh_glide_44k');
    const high = fx.pitch.f0.filter((f) => f > 600).length;
    expect(high).toBeGreaterThan(80);
    const x = fixtureSamples(fx) as Float64Array;
    const a = analyseAudio({ sampleRate: fx.fs, channels: [Float32Array.from(x)] });
    expect(Array.from(a.pitch.f0).filter((f) => f > 600).length).toBe(high);
  });

  for (const name of names) {
    const fx = loadFixture(name);
    const x = fixtureSamples(fx);
    if (typeof x === 'string') {
      failUnreadable(name, x);
      continue;
    }
    it(`${name} (${fx.note})`, () => {
      const audio: AudioData = { sampleRate: fx.fs, channels: [Float32Array.from(x)] };
      expect(audio.channels[0].every((v, i) => v === x[i])).toBe(true);
      const a = analyseAudio(audio);
      expect(a.pitch.ceiling).toBe(LAUGH_PITCH_CEILING);
      expect(a.pitch.nFrames).toBe(fx.pitch.nFrames);
      expect(Math.abs(a.pitch.t1 - fx.pitch.t1)).toBeLessThan(1e-12);
      expect(a.intensity.nFrames).toBe(fx.intensity.nFrames);
      const g = agreement(fx.pitch.f0, a.pitch.f0, fx.intensity.db, a.intensity.db);
      expect(g.voicingAgreement).toBeGreaterThanOrEqual(0.995);
      expect(g.medianRelF0).toBeLessThan(1e-6);
      expect(g.p99RelF0).toBeLessThan(1e-4);
      expect(g.maxDbDiff).toBeLessThan(1e-3);

      // Motion grid: extractFeatures against Praat's own track put through the same mapping.
      const f = extractFeatures(audio);
      const ref: PitchTrack = {
        ...a.pitch,
        t1: fx.pitch.t1,
        dt: fx.pitch.dt,
        nFrames: fx.pitch.nFrames,
        f0: Float64Array.from(fx.pitch.f0),
      };
      const n = f.pitchHz.length;
      const refHz = pitchToGrid(ref, n, f.fps);
      const refDb = dbToGrid(
        {
          t1: fx.intensity.t1 ?? 0,
          dt: fx.intensity.dt,
          nFrames: fx.intensity.nFrames,
          db: Float64Array.from(fx.intensity.db),
        },
        n,
        f.fps,
      );
      const m = agreement(Array.from(refHz), f.pitchHz, Array.from(refDb), f.energyDb);
      expect(m.voicingAgreement).toBeGreaterThanOrEqual(0.995);
      expect(m.medianRelF0).toBeLessThan(1e-6);
      expect(m.maxDbDiff).toBeLessThan(1e-3);
    });
  }
});

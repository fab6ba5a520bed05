import { describe, expect, it } from 'vitest';
import { praatIntensity } from '../../src/analysis/praat-intensity.ts';
import { praatPitch } from '../../src/analysis/praat-pitch.ts';
import { failUnreadable } from './fail-unreadable.ts';
import { agreement, fixtureNames, fixtureRange, fixtureSamples, loadFixture } from './praat-fixtures.ts';

// Acceptance bars of algorithms.md 6.4, against parselmouth 0.4.7 (Praat 6.1.38) fixtures,
// each at the pitch range it was made with (75-600 Hz, or laughmotion's 75-1000 Hz for laugh_*).
describe('Praat agreement (tests/fixtures/praat)', () => {
  const names = fixtureNames();
  it('has the fixture cases', () => {
    for (const n of [
      'speech_44k',
      'speech_48k',
      'vibrato_44k',
      'noise_bursts_44k',
      'silence_44k',
      'clipped_48k',
      'laugh_glide_44k',
      'laugh_cross_48k',
      'laugh_corpus_0',
    ])
      expect(names).toContain(n);
    expect(names.some((n) => n.startsWith('real_'))).toBe(true);
    expect(names.filter((n) => n.startsWith('laugh_real_')).length).toBe(4);
  });

  for (const name of names) {
    const fx = loadFixture(name);
    const samples = fixtureSamples(fx);
    if (typeof samples === 'string') {
      failUnreadable(name, samples);
      continue;
    }
    it(`${name} (${fx.note})`, () => {
      expect(samples.length).toBe(fx.nSamples);
      const p = praatPitch(samples, fx.fs, fixtureRange(fx));
      const i = praatIntensity(samples, fx.fs);
      expect(p.nFrames).toBe(fx.pitch.nFrames);
      expect(Math.abs(p.t1 - fx.pitch.t1)).toBeLessThan(1e-12);
      expect(i.nFrames).toBe(fx.intensity.nFrames);
      if (fx.intensity.t1 !== null) expect(Math.abs(i.t1 - fx.intensity.t1)).toBeLessThan(1e-12);
      // Lags of r past lagsUsed are NaN in the analyser: a read there would show up here.
      expect(p.f0.every(Number.isFinite) && p.strength.every(Number.isFinite)).toBe(true);
      const a = agreement(fx.pitch.f0, p.f0, fx.intensity.db, i.db);
      expect(a.voicingAgreement).toBeGreaterThanOrEqual(0.995);
      expect(a.medianRelF0).toBeLessThan(1e-6);
      expect(a.p99RelF0).toBeLessThan(1e-4);
      expect(a.maxDbDiff).toBeLessThan(1e-3);
    });
  }
});

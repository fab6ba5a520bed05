import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import { generateFamilyEpisode } from '../../src/corpus/simulator/generate.ts';
import { defaultParams } from '../../src/corpus/simulator/params.ts';
import { planOf } from '../../src/corpus/simulator/generate.ts';
import { buildDrive } from '../../src/corpus/simulator/respiration.ts';
import {
  breatheGaps,
  drawMember,
  familyById,
  HELD_OUT_FAMILY,
  VOICE_FAMILIES,
  withBreath,
} from '../../src/corpus/simulator/voice-families.ts';
import { FormatError } from '../../src/core/errors.ts';

describe('voice families', () => {
  const params = defaultParams(1);

  it('draws members inside the family ranges, deterministic per seed', () => {
    for (const f of VOICE_FAMILIES) {
      for (let i = 0; i < 20; i++) {
        const m = drawMember(f, params.subjects[0].voice, new Rng(i));
        expect(m.tractCm).toBeGreaterThanOrEqual(f.tractCm[0]);
        expect(m.tractCm).toBeLessThanOrEqual(f.tractCm[1]);
        expect(m.style.f0MedianHz).toBeGreaterThanOrEqual(f.f0MedianHz[0]);
        expect(m.style.f0MedianHz).toBeLessThanOrEqual(f.f0MedianHz[1]);
        expect(f.sampleRates).toContain(m.voice.recording.sampleRate);
        for (const fm of Object.values(m.voice.tract.formants)) {
          expect(fm[1]).toBeGreaterThan(fm[0]);
          expect(fm[2]).toBeGreaterThan(fm[1]);
        }
        const w = Object.values(m.style.vowelWeights) as number[];
        expect(w.reduce((a, b) => a + b, 0)).toBeCloseTo(1, 9);
      }
      expect(drawMember(f, params.subjects[0].voice, new Rng(5))).toEqual(
        drawMember(f, params.subjects[0].voice, new Rng(5)),
      );
    }
    expect(VOICE_FAMILIES.map((f) => f.id)).toContain(HELD_OUT_FAMILY);
    expect(() => familyById('robots')).toThrow(FormatError);
  });

  it('renders an episode at the member voice and sample rate, its phones tiling the audio', () => {
    const hoarse = familyById('hoarse');
    const a = generateFamilyEpisode(params, hoarse, 2);
    const b = generateFamilyEpisode(params, hoarse, 2);
    expect(a.episode.subject).toBe('hoarse');
    expect(a.episode.audio.sampleRate).toBe(a.member.voice.recording.sampleRate);
    expect(
      Buffer.from(a.episode.audio.channels[0].buffer).equals(Buffer.from(b.episode.audio.channels[0].buffer)),
    ).toBe(true);
    const dur = a.episode.audio.channels[0].length / a.episode.audio.sampleRate;
    expect(a.episode.phones[0].start).toBe(0);
    expect(a.episode.phones[a.episode.phones.length - 1].end).toBeCloseTo(dur, 9);
    const peak = a.episode.audio.channels[0].reduce((m, v) => Math.max(m, Math.abs(v)), 0);
    expect(peak).toBeGreaterThan(0.01);
    expect(peak).toBeLessThanOrEqual(1);
  });

  it('breathes the glottal gaps between pulses: fricative, a drive floor for the voice only', () => {
    const plan = planOf(params, 's1', 4);
    const drive = buildDrive(plan, params.respiration);
    const member = drawMember(withBreath(familyById('men')), params.subjects[0].voice, new Rng(3));
    // Without the breath variant a member never breathes its gaps and keeps the table's a.
    const plain = drawMember(familyById('men'), params.subjects[0].voice, new Rng(3));
    expect(plain.pBreathGap).toBe(0);
    expect(member.pBreathGap).toBeGreaterThanOrEqual(0);
    expect(withBreath(familyById('breathy')).pBreathGap).toEqual([0.2, 0.8]);
    const inner = plan.phones.filter(
      (p, i) =>
        p.label === 'sil' &&
        i > 0 &&
        i + 1 < plan.phones.length &&
        plan.phones[i - 1].label !== 'sil' &&
        plan.phones[i - 1].airflow === 'exhale' &&
        plan.phones[i + 1].airflow === 'exhale',
    );
    expect(inner.length).toBeGreaterThan(2);
    const none = breatheGaps(plan, drive, { ...member, pBreathGap: 0 }, new Rng(1));
    expect(none.plan.phones).toEqual(plan.phones);
    expect(none.voiceDrive.exhale).toEqual(drive.exhale);
    const all = breatheGaps(plan, drive, { ...member, pBreathGap: 1, breathGapDb: -10 }, new Rng(1));
    const silBefore = plan.phones.filter((p) => p.label === 'sil').length;
    expect(all.plan.phones.filter((p) => p.label === 'sil').length).toBe(silBefore - inner.length);
    for (const g of inner) {
      const b = all.plan.phones.find((p) => p.start === g.start) as (typeof plan.phones)[number];
      expect(b.label).toBe('fricative');
      expect(b.airflow).toBe('exhale');
      const mid = Math.round(((g.start + g.end) / 2) * drive.rate);
      expect(all.voiceDrive.exhale[mid]).toBeGreaterThanOrEqual(10 ** (-10 / 20) * b.loudness - 1e-12);
    }
    // The body's drive and plan are not touched.
    expect(drive.exhale).toEqual(buildDrive(plan, params.respiration).exhale);
  });
});

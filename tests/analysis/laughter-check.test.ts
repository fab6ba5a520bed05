import { describe, expect, it } from 'vitest';
import { extractFeatures } from '../../src/analysis/features.ts';
import { checkLaughter, describeLaughterCheck } from '../../src/analysis/laughter-check.ts';
import { readAudioFile } from '../../src/analysis/node/read-audio-file.ts';
import { generateEpisode } from '../../src/corpus/simulator/generate.ts';
import { defaultParams, mergeParams } from '../../src/corpus/simulator/params.ts';
import type { AudioData } from '../../src/core/types.ts';
import { pinkNoise } from './signals.ts';

const REAL = '../shared/real-laughs';

const tone = (seconds: number, sampleRate: number, am = 0): AudioData => ({
  sampleRate,
  channels: [
    Float32Array.from(
      { length: seconds * sampleRate },
      (_, i) =>
        0.3 *
        (1 - am + am * Math.sin((2 * Math.PI * i) / sampleRate)) *
        Math.sin((2 * Math.PI * 220 * i) / sampleRate),
    ),
  ],
});

const check = (a: AudioData) => checkLaughter(extractFeatures(a));

describe('laughter check', () => {
  it('flags three minutes of pink noise as noise, not laughter', () => {
    const c = check(pinkNoise(180, 8000, 1));
    expect(c.verdict).toBe('not-laughter');
    expect(c.kind).toBe('noise');
    expect(c.laughFraction).toBeLessThan(0.05);
    expect(c.soundingSeconds).toBeGreaterThan(170);
    expect(describeLaughterCheck(c)).toMatch(/does not look like laughter.*noise/);
  });

  it('flags a steady tone, a slowly swelling one and a 4.5 Hz tremolo on one note as a tone or music', () => {
    const tremolo = {
      sampleRate: 16000,
      channels: [
        Float32Array.from(
          { length: 6 * 16000 },
          (_, i) =>
            0.3 *
            (0.5 + 0.5 * Math.sin((2 * Math.PI * 4.5 * i) / 16000)) *
            Math.sin((2 * Math.PI * 220 * i) / 16000),
        ),
      ],
    };
    for (const a of [tone(6, 16000), tone(6, 16000, 0.4), tremolo]) {
      const c = check(a);
      expect(c.verdict).toBe('not-laughter');
      expect(c.kind).toBe('tone-or-music');
    }
  });

  it('says silence is silence', () => {
    expect(check({ sampleRate: 16000, channels: [new Float32Array(32000)] }).verdict).toBe('silence');
  });

  it('passes the four real laughs; finds the speech before the laugh in one of them', () => {
    for (const f of ['ss13_tg__manlaugh1.ogg', 'ss13_tg__manlaugh2.ogg', 'ss13_tg__womanlaugh.ogg']) {
      const c = check(readAudioFile(`${REAL}/${f}`));
      expect(c.verdict, f).toBe('laughter');
    }
    // korymath: a voice speaking, then the laugh its README places at 2.645-5.262 s.
    const k = check(readAudioFile(`${REAL}/korymath_justforlaughs__example_audio.wav`));
    expect(k.laughFraction).toBeGreaterThan(0.4);
    const early = k.windows.filter((w) => w.t + 1.2 <= 2.4);
    const late = k.windows.filter((w) => w.t >= 2.6);
    expect(early.length).toBeGreaterThan(2);
    expect(early.every((w) => !w.laugh)).toBe(true);
    expect(late.filter((w) => w.laugh).length / late.length).toBeGreaterThan(0.7);
  });

  it('passes simulated laughs (seeded episodes of the corpus simulator)', () => {
    const params = mergeParams(defaultParams(5), { synth: { sampleRate: 16000 } });
    const fractions: number[] = [];
    for (const [subject, i] of [
      ['s1', 0],
      ['s2', 1],
      ['s3', 2],
    ] as const) {
      const c = check(generateEpisode(params, subject, i).episode.audio);
      fractions.push(c.laughFraction);
      expect(c.verdict, `${subject} ${i}`).not.toBe('not-laughter');
    }
    expect(Math.max(...fractions)).toBeGreaterThan(0.5);
  });

  it('does not take the level for the rhythm: the same laugh 30 dB quieter gets the same verdict', () => {
    const a = readAudioFile(`${REAL}/ss13_tg__manlaugh2.ogg`);
    const quiet = { sampleRate: a.sampleRate, channels: a.channels.map((c) => c.map((v) => v * 0.0316)) };
    expect(check(quiet).laughFraction).toBeCloseTo(check(a).laughFraction, 1);
  });
});

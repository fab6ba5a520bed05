/**
 * The shipped model on REAL laughs (../shared/real-laughs, no labels): its output must not depend
 * on the recording's level, and its intensity must not be all one value; plus the AVLC reader and
 * the share distances the real-audio report uses.
 */
import { readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import { readAudioFile } from '../../src/analysis/node/read-audio-file.ts';
import { FormatError } from '../../src/core/errors.ts';
import { PHONES } from '../../src/core/phonemes.ts';
import type { AudioData } from '../../src/core/types.ts';
import { parseAvlcSequences } from '../../src/transcription/avlc.ts';
import { frameLabels } from '../../src/transcription/evaluate-transcription.ts';
import {
  highTimeShare,
  jensenShannon,
  laughStatistics,
  shareVector,
  totalVariation,
} from '../../src/transcription/laugh-statistics.ts';
import { loadPhoneModelFile } from '../../src/transcription/node/load-model-file.ts';
import type { PhoneModel } from '../../src/transcription/phone-model.ts';
import { transcribe } from '../../src/transcription/transcribe.ts';

const DIR = '../shared/real-laughs';
let model: PhoneModel;
beforeAll(async () => {
  model = await loadPhoneModelFile('models/phones.onnx');
});

const scaled = (a: AudioData, db: number): AudioData => ({
  sampleRate: a.sampleRate,
  channels: a.channels.map((c) => c.map((v) => v * 10 ** (db / 20))),
});

describe('transcription of real laughs does not depend on the recording level', () => {
  for (const file of ['korymath_justforlaughs__example_audio.wav', 'ss13_tg__manlaugh1.ogg']) {
    it(`${file} at -20 and +20 dB: few frames change label, the high share moves a few points`, async () => {
      const audio = readAudioFile(`${DIR}/${file}`);
      const ref = await transcribe(audio, model);
      const n = Math.round((audio.channels[0].length / audio.sampleRate) * 125);
      const refFrames = frameLabels(ref, n, 125);
      const refHigh = highTimeShare(ref);
      // Not all one intensity: a level-invariant cue gives a mix on a real laugh.
      expect(refHigh).toBeGreaterThan(0.05);
      expect(refHigh).toBeLessThan(0.95);
      for (const db of [-20, 20]) {
        const segs = await transcribe(scaled(audio, db), model);
        const h = frameLabels(segs, n, 125);
        let changed = 0;
        for (let k = 0; k < n; k++) if (h[k].label !== refFrames[k].label) changed++;
        expect(changed / n).toBeLessThan(0.05);
        expect(Math.abs(highTimeShare(segs) - refHigh)).toBeLessThan(0.05);
      }
    });
  }
});

describe('the shipped model on the four real laughs, beside the five transcribed AVLC laughs', () => {
  it('gives every recording a vowel, and pooled silence and a + e + o shares within 10 points of AVLC', async () => {
    const files = [
      'korymath_justforlaughs__example_audio.wav',
      'ss13_tg__manlaugh1.ogg',
      'ss13_tg__manlaugh2.ogg',
      'ss13_tg__womanlaugh.ogg',
    ];
    const vowels = new Set(['a', 'e', 'ic', 'o']);
    const transcriptions = [];
    for (const f of files) {
      const segs = await transcribe(readAudioFile(`${DIR}/${f}`), model);
      expect(segs.some((s) => vowels.has(s.label))).toBe(true);
      transcriptions.push(segs);
    }
    const avlc = parseAvlcSequences(
      readFileSync(`${DIR}/avlc-sequences.json`, 'utf8'),
      'avlc-sequences.json',
    );
    const share = (st: ReturnType<typeof laughStatistics>, labels: string[]) => {
      const v = shareVector(st, PHONES);
      return labels.reduce((a, l) => a + v[PHONES.indexOf(l as (typeof PHONES)[number])], 0);
    };
    const real = laughStatistics(transcriptions);
    const ref = laughStatistics(avlc.map((l) => l.phones));
    expect(Math.abs(share(real, ['sil']) - share(ref, ['sil']))).toBeLessThanOrEqual(0.1);
    expect(Math.abs(share(real, ['a', 'e', 'o']) - share(ref, ['a', 'e', 'o']))).toBeLessThanOrEqual(0.1);
  });
});

describe('AVLC sequences and share distances', () => {
  it('reads the five AVLC laughs: 141 phones, glotstop mapped, contours at 10 ms', () => {
    const laughs = parseAvlcSequences(readFileSync(`${DIR}/avlc-sequences.json`, 'utf8'));
    expect(laughs.length).toBe(5);
    expect(laughs.reduce((s, l) => s + l.phones.length, 0)).toBe(141);
    for (const l of laughs) {
      expect(l.phones[0].start).toBe(0);
      expect(l.phones[l.phones.length - 1].end).toBeCloseTo(l.duration, 9);
      expect(l.phones.every((p) => (PHONES as readonly string[]).includes(p.label))).toBe(true);
    }
    // The first laugh: 12.84 s of labels, 1279 contour frames of 10 ms.
    expect(laughs[0].duration).toBeCloseTo(12.84, 9);
    expect(laughs[0].energy.length).toBe(1279);
    // laughter-facts.md: fricative 31 %, sil 30 % of the 141 phones (repeats not merged).
    const all = laughs.flatMap((l) => l.phones);
    expect(all.filter((p) => p.label === 'fricative').length / 141).toBeCloseTo(0.31, 2);
    expect(all.filter((p) => p.label === 'sil').length / 141).toBeCloseTo(0.3, 2);
    // Syllable rate of the pooled laughs in the published 3.6-5.6 Hz band.
    const st = laughStatistics(laughs.map((l) => l.phones));
    expect(st.syllableRateHz).toBeGreaterThan(3.6);
    expect(st.syllableRateHz).toBeLessThan(5.6);
  });

  it('bad AVLC input is a FormatError naming the place', () => {
    expect(() => parseAvlcSequences('{', 'a.json')).toThrow(/a\.json: JSON text/);
    const bad = JSON.stringify({
      laughs: [{ name: 'x', phonemes: ['sil', 'zz'], durSeq: [1, 2], speechEnergy: [], speechPitch: [] }],
    });
    expect(() => parseAvlcSequences(bad, 'a.json')).toThrow(FormatError);
    expect(() => parseAvlcSequences(bad, 'a.json')).toThrow(/\$\.laughs\.0\.phonemes\.1/);
  });

  it('total variation and Jensen-Shannon: 0 for equal shares, 1 for disjoint ones, symmetric', () => {
    expect(totalVariation([0.5, 0.5, 0], [0.5, 0.5, 0])).toBe(0);
    expect(totalVariation([1, 0], [0, 1])).toBe(1);
    expect(jensenShannon([1, 0], [0, 1])).toBeCloseTo(1, 12);
    expect(jensenShannon([0.2, 0.8], [0.2, 0.8])).toBeCloseTo(0, 12);
    // JS([1,0],[0.5,0.5]) = 0.5 KL(p||m) + 0.5 KL(q||m), m = [0.75, 0.25], in bits.
    const js = 0.5 * Math.log2(1 / 0.75) + 0.5 * (0.5 * Math.log2(0.5 / 0.75) + 0.5 * Math.log2(0.5 / 0.25));
    expect(jensenShannon([1, 0], [0.5, 0.5])).toBeCloseTo(js, 12);
    expect(jensenShannon([0.5, 0.5], [1, 0])).toBeCloseTo(js, 12);
    const st = laughStatistics([
      [
        { label: 'sil', intensity: null, start: 0, end: 1 },
        { label: 'a', intensity: 'high', start: 1, end: 1.5 },
        { label: 'fricative', intensity: 'low', start: 1.5, end: 3 },
      ],
    ]);
    expect(shareVector(st, ['sil', 'a', 'ic'])).toEqual([1 / 3, 1 / 3, 0]);
  });
});

import { describe, expect, it } from 'vitest';
import type { PhoneSegment } from '../../src/core/types.ts';
import {
  boundaries,
  boundaryF1,
  editDistance,
  frameAccuracy,
  frameLabels,
  phoneErrorRate,
  poolScores,
  scoreTranscription,
} from '../../src/transcription/evaluate-transcription.ts';

const seg = (
  label: PhoneSegment['label'],
  start: number,
  end: number,
  intensity: 'low' | 'high' | null = null,
): PhoneSegment => ({
  label,
  start,
  end,
  intensity: label === 'sil' ? null : (intensity ?? 'low'),
});

describe('transcription metrics on hand-made cases', () => {
  it('edit distance: classic examples', () => {
    expect(editDistance([...'kitten'], [...'sitting'])).toBe(3);
    expect(editDistance([], ['a', 'b'])).toBe(2);
    expect(editDistance(['a'], ['a'])).toBe(0);
  });

  it('phone error rate merges repeats and treats gaps as silence', () => {
    const ref = [seg('sil', 0, 0.5), seg('fricative', 0.5, 0.6), seg('a', 0.6, 0.7), seg('sil', 0.7, 1)];
    // Hypothesis: a repeated 'a' (merged), a substitution fricative -> ne, and a gap instead of sil.
    const hyp = [seg('ne', 0.5, 0.6), seg('a', 0.6, 0.65), seg('a', 0.65, 0.7)];
    // Sequences: ref sil fricative a sil ; hyp sil ne a  (trailing gap not covered: no duration given)
    // -> 1 substitution + 1 deletion over 4 reference phones.
    expect(phoneErrorRate(ref, hyp)).toBeCloseTo(2 / 4, 12);
    expect(phoneErrorRate(ref, ref)).toBe(0);
  });

  it('frame accuracy on the 125 fps grid', () => {
    // 1 s = 125 frames; hypothesis wrong on [0.5, 0.6): frames 63..74 -> 12 frames wrong... k/125 in [0.5,0.6) is k=63..74.
    const ref = [seg('sil', 0, 0.5), seg('a', 0.5, 1)];
    const hyp = [seg('sil', 0, 0.6), seg('a', 0.6, 1)];
    const r = frameLabels(ref, 125, 125);
    const h = frameLabels(hyp, 125, 125);
    expect(r[62].label).toBe('sil');
    expect(r[63].label).toBe('a');
    expect(h[74].label).toBe('sil');
    expect(h[75].label).toBe('a');
    expect(frameAccuracy(r, h)).toBeCloseTo(1 - 12 / 125, 12);
  });

  it('boundaries are the label changes inside the recording; F1 matches one-to-one within 20 ms', () => {
    const ref = [seg('sil', 0, 0.3), seg('fricative', 0.3, 0.42), seg('a', 0.42, 0.5), seg('sil', 0.5, 1)];
    expect(boundaries(ref, 1)).toEqual([0.3, 0.42, 0.5]);
    // Two hypothesis boundaries near 0.3 (only one can match), 0.44 is within 20 ms of 0.42, 0.53 is not near 0.5.
    const s = boundaryF1([0.3, 0.42, 0.5], [0.29, 0.305, 0.44, 0.53], 0.02);
    expect(s.matched).toBe(2);
    expect(s.precision).toBeCloseTo(2 / 4, 12);
    expect(s.recall).toBeCloseTo(2 / 3, 12);
    expect(s.f1).toBeCloseTo((2 * 0.5 * (2 / 3)) / (0.5 + 2 / 3), 12);
    expect(boundaryF1([], [], 0.02).f1).toBe(1);
    expect(boundaryF1([], [0.1], 0.02).f1).toBe(0);
    expect(boundaryF1([0.1], [0.1], 0.02).f1).toBe(1);
  });

  it('intensity accuracy counts frames where both sides are non-silent', () => {
    const ref = [seg('sil', 0, 0.2), seg('a', 0.2, 0.6, 'high'), seg('sil', 0.6, 1)];
    const hyp = [
      seg('sil', 0, 0.4),
      seg('a', 0.4, 0.5, 'high'),
      seg('e', 0.5, 0.6, 'low'),
      seg('sil', 0.6, 1),
    ];
    const s = scoreTranscription(ref, hyp, 1);
    // Frames both non-silent: k/125 in [0.4, 0.6): k = 50..74 (25 frames); 'high' agrees on [0.4, 0.5): k = 50..62 (13).
    expect(s.intensityFrames).toBe(25);
    expect(s.intensityAccuracy).toBeCloseTo(13 / 25, 12);
    expect(s.refPhones).toBe(3);
    expect(s.hypPhones).toBe(4);
  });

  it('pooled scores weight by frames and phones, perfect hypothesis scores perfectly', () => {
    const ref = [
      seg('sil', 0, 0.3),
      seg('fricative', 0.3, 0.42, 'high'),
      seg('a', 0.42, 0.5, 'low'),
      seg('sil', 0.5, 1),
    ];
    const p = poolScores([
      { ref, hyp: ref, duration: 1 },
      { ref, hyp: [seg('sil', 0, 1)], duration: 1 },
    ]);
    expect(p.phoneErrorRate).toBeCloseTo((0 + 3) / 8, 12); // second: sil vs sil fric a sil -> 3 deletions
    expect(p.frameAccuracy).toBeCloseTo((125 + 125 - 25) / 250, 12); // frames 38..62 are non-silent: 25
    expect(p.boundary.recall).toBeCloseTo(3 / 6, 12);
    expect(p.boundary.precision).toBe(1);
    expect(p.intensityAccuracy).toBe(1);
  });
});

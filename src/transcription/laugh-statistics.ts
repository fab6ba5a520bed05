/**
 * Descriptive statistics of transcriptions, to compare an automatic transcription of unlabelled
 * real laughs with the transcribed AVLaughterCycle sequences (../shared/laughter-facts.md):
 * phone shares (by count, adjacent repeats merged), mean and median durations, and the syllable
 * rate: 1 / median interval between successive vowel onsets inside a bout (intervals under
 * 0.5 s, so pauses between bouts do not count).
 */
import type { Phone } from '../core/phonemes.ts';
import type { PhoneSegment } from '../core/types.ts';
import { timeline } from './evaluate-transcription.ts';
import { median } from '../core/median.ts';

/** Vowel-like phones: the nucleus of a laugh syllable. */
export const NUCLEI: ReadonlySet<Phone> = new Set<Phone>(['ic', 'e', 'o', 'a', 'cackle', 'grunt', 'nasal']);
export const MAX_SYLLABLE_INTERVAL = 0.5;

export interface PhoneStats {
  count: number;
  share: number;
  meanDuration: number;
  medianDuration: number;
  high: number;
}

export interface LaughStats {
  phones: number;
  totalDuration: number;
  byLabel: Partial<Record<Phone, PhoneStats>>;
  /** Syllable intervals inside bouts (s). */
  syllableIntervals: number[];
  /** 1 / median syllable interval, Hz (NaN when fewer than 2 syllables in any bout). */
  syllableRateHz: number;
}

export function laughStatistics(transcriptions: readonly (readonly PhoneSegment[])[]): LaughStats {
  const durs = new Map<Phone, number[]>();
  const highs = new Map<Phone, number>();
  const intervals: number[] = [];
  let total = 0;
  let n = 0;
  for (const segs of transcriptions) {
    // Intensity of a merged run: high if any part is high.
    const tl = timeline(segs);
    for (const s of tl) {
      const d = s.end - s.start;
      total += d;
      n++;
      if (!durs.has(s.label)) durs.set(s.label, []);
      durs.get(s.label)?.push(d);
      const isHigh = segs.some(
        (x) => x.label === s.label && x.intensity === 'high' && x.start < s.end && x.end > s.start,
      );
      if (isHigh) highs.set(s.label, (highs.get(s.label) ?? 0) + 1);
    }
    let lastOnset = Number.NaN;
    for (const s of tl) {
      if (!NUCLEI.has(s.label)) continue;
      const gap = s.start - lastOnset;
      if (gap > 0 && gap < MAX_SYLLABLE_INTERVAL) intervals.push(gap);
      lastOnset = s.start;
    }
  }
  const byLabel: Partial<Record<Phone, PhoneStats>> = {};
  for (const [label, ds] of [...durs.entries()].sort((a, b) => b[1].length - a[1].length)) {
    byLabel[label] = {
      count: ds.length,
      share: ds.length / n,
      meanDuration: ds.reduce((a, b) => a + b, 0) / ds.length,
      medianDuration: median(ds),
      high: highs.get(label) ?? 0,
    };
  }
  const mi = median(intervals);
  return {
    phones: n,
    totalDuration: total,
    byLabel,
    syllableIntervals: intervals,
    syllableRateHz: mi > 0 ? 1 / mi : Number.NaN,
  };
}

/** Phone shares (by merged-run count) in PHONES order, from laughStatistics. */
export function shareVector(st: LaughStats, labels: readonly Phone[]): number[] {
  return labels.map((l) => st.byLabel[l]?.share ?? 0);
}

/** Total variation distance 0.5 * sum |p - q| (0 = same shares, 1 = disjoint). */
export function totalVariation(p: readonly number[], q: readonly number[]): number {
  let s = 0;
  for (let i = 0; i < p.length; i++) s += Math.abs(p[i] - q[i]);
  return 0.5 * s;
}

/** Jensen-Shannon divergence in bits (0 = same, 1 = disjoint); inputs are normalised first. */
export function jensenShannon(p: readonly number[], q: readonly number[]): number {
  const sp = p.reduce((a, b) => a + b, 0);
  const sq = q.reduce((a, b) => a + b, 0);
  if (!(sp > 0) || !(sq > 0)) return Number.NaN;
  let js = 0;
  for (let i = 0; i < p.length; i++) {
    const a = p[i] / sp;
    const b = q[i] / sq;
    const m = 0.5 * (a + b);
    if (a > 0) js += 0.5 * a * Math.log2(a / m);
    if (b > 0) js += 0.5 * b * Math.log2(b / m);
  }
  return js;
}

/** Share of non-silent time labelled high (NaN when nothing is non-silent). */
export function highTimeShare(segments: readonly PhoneSegment[]): number {
  let all = 0;
  let high = 0;
  for (const s of segments) {
    if (s.label === 'sil') continue;
    all += s.end - s.start;
    if (s.intensity === 'high') high += s.end - s.start;
  }
  return all > 0 ? high / all : Number.NaN;
}

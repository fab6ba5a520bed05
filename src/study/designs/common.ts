/**
 * Parts several designs share: a choice among the stimuli shown, a rating on a points-point scale,
 * the Latin-square assignment of one stimulus per trial, and per-condition rating statistics (mean
 * with a t-based 95% interval; Welch's t-test between two conditions, ../shared/algorithms.md 5.5).
 */
import { z } from 'zod';
import { meanConfidenceInterval } from '../../evaluation/stats/t-quantile.ts';
import { welchT } from '../../evaluation/stats/welch-t.ts';
import type { AnswerRow, DesignManifest, ShownTrial, StoredAnswer } from './design.ts';

export const mean = (x: readonly number[]): number =>
  x.length ? x.reduce((a, b) => a + b, 0) / x.length : Number.NaN;

export function sd(x: readonly number[]): number {
  if (x.length < 2) return Number.NaN;
  const m = mean(x);
  return Math.sqrt(x.reduce((a, b) => a + (b - m) ** 2, 0) / (x.length - 1));
}

/** Answer = the id of one of the stimuli shown. */
export function choiceSchema(shown: readonly string[], what = 'animations'): z.ZodType<string> {
  const expected = `the id of one of the ${shown.length} ${what} shown: ${shown.join(' or ')}`;
  return z.enum(shown as [string, ...string[]], { error: expected });
}

export function storeChoice(value: string | number, trial: ShownTrial): StoredAnswer {
  const st = trial.stimuli.find((s) => s.id === value)!;
  return { stimulusId: st.id, condition: st.condition, value: null };
}

/** Answer = an integer rating 1..points. */
export function ratingSchema(points: number): z.ZodType<number> {
  const expected = `an integer rating 1..${points}`;
  return z.int(expected).min(1, expected).max(points, expected);
}

/** A rating is about the one stimulus shown. */
export function storeRating(value: string | number, trial: ShownTrial): StoredAnswer {
  return { stimulusId: trial.stimuli[0].id, condition: trial.stimuli[0].condition, value: Number(value) };
}

/**
 * Latin square over the K conditions: pattern g shows sample s in condition (s + g) mod K, so every
 * pattern sees every condition and, balanced over patterns, every clip is rated equally often.
 */
export function latinSquareStimulus(m: DesignManifest, sampleIndex: number, pattern: number): string[] {
  const K = m.conditions.length;
  return [m.samples[sampleIndex].stimuli[(sampleIndex + pattern) % K].id];
}

export interface RatingCell {
  n: number;
  mean: number;
  sd: number;
  ci95: [number, number];
}

export interface WelchResult {
  t: number;
  df: number;
  pValue: number;
  meanDifference: number;
}

export function ratingCell(values: readonly number[]): RatingCell {
  const ci = meanConfidenceInterval(values);
  return { n: ci.n, mean: ci.mean, sd: ci.sd, ci95: [ci.lo, ci.hi] };
}

/** Welch's t-test of a against b, or null with fewer than two ratings on a side. */
export function welchOrNull(a: readonly number[], b: readonly number[]): WelchResult | null {
  return a.length >= 2 && b.length >= 2 ? welchT(a, b) : null;
}

/** Ratings of one question per condition id. */
export function ratingsByCondition(
  m: DesignManifest,
  rows: readonly AnswerRow[],
  question: string,
): Record<string, number[]> {
  const out: Record<string, number[]> = {};
  for (const c of m.conditions) out[c.id] = [];
  for (const r of rows)
    if (r.question === question && r.value !== null && out[r.condition]) out[r.condition].push(r.value);
  return out;
}

/** Mean rating per sample and condition (which clip was rated how). */
export function perSampleMeans(
  m: DesignManifest,
  rows: readonly AnswerRow[],
  question: string,
): { sampleId: string; condition: string; n: number; mean: number }[] {
  return m.samples.flatMap((s) =>
    m.conditions.map((c) => {
      const v = rows
        .filter(
          (r) => r.question === question && r.sampleId === s.id && r.condition === c.id && r.value !== null,
        )
        .map((r) => r.value as number);
      return { sampleId: s.id, condition: c.id, n: v.length, mean: mean(v) };
    }),
  );
}

export const pct = (x: number) => (Number.isFinite(x) ? `${(100 * x).toFixed(1)}%` : 'n/a');
export const num = (x: number, d = 2) => (Number.isFinite(x) ? x.toFixed(d) : 'n/a');
export const pval = (p: number) =>
  !Number.isFinite(p) ? 'n/a' : p < 1e-4 ? p.toExponential(2) : p.toFixed(4);

export function conditionLabel(m: DesignManifest, id: string): string {
  return m.conditions.find((c) => c.id === id)?.label ?? id;
}

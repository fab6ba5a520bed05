/**
 * Analysis of a study's answers: who took part (counts, age and gender as the paper reports them), data
 * quality, and the design's own analysis (designs/*.ts: pairwise shares with Wilson intervals, Likert
 * and MOS means with t intervals and Welch's tests). Like the paper, each answer counts as one
 * observation (a participant answers every sample); the designs report the per-participant spread
 * beside it where it matters.
 */
import { sd } from './designs/common.ts';
import type { AnswerRow } from './designs/index.ts';
import { designOf, type StudyManifest } from './manifest.ts';

export type { AnswerRow } from './designs/index.ts';

export interface Demographics {
  /** Participants who gave an age, and its mean, sd, range (the paper reports these). */
  ageN: number;
  ageMean: number;
  ageSd: number;
  ageMin: number;
  ageMax: number;
  /** Counts per answer, "not given" included. */
  gender: Record<string, number>;
}

export function demographicsSummary(
  people: readonly { age: number | null; gender: string | null }[],
): Demographics {
  const ages = people.map((p) => p.age).filter((a): a is number => a !== null);
  const gender: Record<string, number> = {};
  for (const p of people) gender[p.gender ?? 'not given'] = (gender[p.gender ?? 'not given'] ?? 0) + 1;
  return {
    ageN: ages.length,
    ageMean: ages.length ? ages.reduce((a, b) => a + b, 0) / ages.length : Number.NaN,
    ageSd: sd(ages),
    ageMin: ages.length ? Math.min(...ages) : Number.NaN,
    ageMax: ages.length ? Math.max(...ages) : Number.NaN,
    gender,
  };
}

export interface StudyAnalysis<R = unknown> {
  design: string;
  study: string;
  participants: { total: number; finished: number; simulated: number; demographics?: Demographics };
  /** Data quality: trials, those answered sooner (server clock) than the clip lasts, mean plays per trial. */
  quality?: { trials: number; tooFast: number; meanPlays: number };
  /** The study's conditions in order ([focus, reference, ...]). */
  conditions: { id: string; label: string }[];
  /** The design's analysis (its shape is the design's, e.g. PairwiseQuestionResult[]). */
  results: R;
}

export function analyzeStudy<R = unknown>(
  m: StudyManifest,
  rows: readonly AnswerRow[],
  participants: StudyAnalysis['participants'],
  quality?: StudyAnalysis['quality'],
): StudyAnalysis<R> {
  return {
    design: m.design,
    study: m.name,
    participants,
    quality,
    conditions: m.conditions.map((c) => ({ id: c.id, label: c.label })),
    results: designOf(m).analyze(m, rows) as R,
  };
}

const num = (x: number, d = 2) => (Number.isFinite(x) ? x.toFixed(d) : 'n/a');

/** Plain-text report: the participants, then the design's tables. */
export function analysisText(a: StudyAnalysis, m: StudyManifest): string {
  const lines: string[] = [];
  const sim = a.participants.simulated;
  lines.push(
    `Study ${a.study} (${a.design}): ${a.participants.finished} finished of ${a.participants.total} participants` +
      (sim ? `; ${sim} SIMULATED participants (dry run, not people)` : ''),
  );
  lines.push(m.dataNote);
  if (sim)
    lines.push(
      "Simulated answers follow values assumed by the design (for pairwise, the paper's reported preferences) by construction: this checks the pipeline, not the models.",
    );
  const d = a.participants.demographics;
  if (d) {
    const g = Object.entries(d.gender)
      .map(([k, n]) => `${n} ${k}`)
      .join(', ');
    lines.push(
      `Age (${d.ageN} gave it): mean ${num(d.ageMean, 1)}, SD ${num(d.ageSd, 1)}, range ${num(d.ageMin, 0)}-${num(d.ageMax, 0)}; gender: ${g}`,
    );
  }
  const qa = a.quality;
  if (qa)
    lines.push(
      `Trials: ${qa.trials}, played ${num(qa.meanPlays, 2)} times on average; answered sooner than the clip lasts (server clock): ${qa.tooFast}`,
    );
  lines.push('', ...designOf(m).report(a.results, m));
  return lines.join('\n');
}

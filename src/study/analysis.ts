/**
 * Analysis of the study's answers (paper section 4.2). Pairwise: per question, the share of choices for
 * the focus condition (CTPLHMM) with its Wilson 95% interval (../shared/algorithms.md 5.4) and an exact
 * two-sided binomial test against 50%. Likert: per question and condition, mean with a t-based 95%
 * interval, and Welch's t-test between the two conditions (algorithms.md 5.5). Like the paper, each
 * answer counts as one observation (a participant answers every sample); the per-participant spread is
 * reported beside it so the dependence can be judged.
 */
import { binomialTestTwoSided } from '../evaluation/stats/binomial.ts';
import { meanConfidenceInterval } from '../evaluation/stats/t-quantile.ts';
import { welchT } from '../evaluation/stats/welch-t.ts';
import { wilsonInterval } from '../evaluation/stats/wilson.ts';
import type { ConditionId, StudyManifest } from './manifest.ts';
import type { QuestionId } from './questions.ts';

/** One answer to one question. Pairwise: `condition` = the chosen condition, value null. Likert: the shown condition and the 1-5 value. */
export interface AnswerRow {
  participant: number;
  sampleId: string;
  question: QuestionId;
  condition: ConditionId;
  value: number | null;
}

export interface PairwiseQuestionResult {
  question: QuestionId;
  label: string;
  n: number;
  k: number;
  share: number;
  ci95: [number, number];
  pValue: number;
  perSample: { sampleId: string; n: number; k: number; share: number }[];
  /** Distribution over participants of their own share (mean, sd, participants). */
  perParticipant: { participants: number; meanShare: number; sdShare: number };
}

export interface LikertCell {
  n: number;
  mean: number;
  sd: number;
  ci95: [number, number];
}

export interface LikertQuestionResult {
  question: QuestionId;
  label: string;
  cells: Record<string, LikertCell>;
  welch: { t: number; df: number; pValue: number; meanDifference: number } | null;
  perSample: { sampleId: string; condition: ConditionId; n: number; mean: number }[];
}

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

export interface StudyAnalysis {
  design: StudyManifest['design'];
  study: string;
  participants: { total: number; finished: number; simulated: number; demographics?: Demographics };
  /** Data quality: trials, those answered sooner (server clock) than the clip lasts, mean plays per trial. */
  quality?: { trials: number; tooFast: number; meanPlays: number };
  focus: { id: ConditionId; label: string };
  reference: { id: ConditionId; label: string };
  pairwise: PairwiseQuestionResult[] | null;
  likert: LikertQuestionResult[] | null;
}

function sd(x: number[]): number {
  if (x.length < 2) return Number.NaN;
  const m = x.reduce((a, b) => a + b, 0) / x.length;
  return Math.sqrt(x.reduce((a, b) => a + (b - m) ** 2, 0) / (x.length - 1));
}

export function analyzeStudy(
  m: StudyManifest,
  rows: readonly AnswerRow[],
  participants: StudyAnalysis['participants'],
  quality?: StudyAnalysis['quality'],
): StudyAnalysis {
  const [focus, reference] = m.conditions;
  const base = { design: m.design, study: m.name, participants, quality, focus, reference };
  if (m.design === 'pairwise') {
    const pairwise = m.questions.map((q): PairwiseQuestionResult => {
      const qr = rows.filter((r) => r.question === q.id);
      const n = qr.length;
      const k = qr.filter((r) => r.condition === focus.id).length;
      const perSample = m.samples.map((s) => {
        const sr = qr.filter((r) => r.sampleId === s.id);
        const sk = sr.filter((r) => r.condition === focus.id).length;
        return { sampleId: s.id, n: sr.length, k: sk, share: sr.length ? sk / sr.length : Number.NaN };
      });
      const byP = new Map<number, number[]>();
      for (const r of qr) {
        const a = byP.get(r.participant) ?? [];
        a.push(r.condition === focus.id ? 1 : 0);
        byP.set(r.participant, a);
      }
      const shares = [...byP.values()].map((a) => a.reduce((x, y) => x + y, 0) / a.length);
      return {
        question: q.id,
        label: q.short,
        n,
        k,
        share: n ? k / n : Number.NaN,
        ci95: n ? wilsonInterval(k, n) : [Number.NaN, Number.NaN],
        pValue: n ? binomialTestTwoSided(k, n, 0.5) : Number.NaN,
        perSample,
        perParticipant: {
          participants: shares.length,
          meanShare: shares.length ? shares.reduce((a, b) => a + b, 0) / shares.length : Number.NaN,
          sdShare: sd(shares),
        },
      };
    });
    return { ...base, pairwise, likert: null };
  }
  const likert = m.questions.map((q): LikertQuestionResult => {
    const qr = rows.filter((r) => r.question === q.id && r.value !== null);
    const cells: Record<string, LikertCell> = {};
    const values: Record<string, number[]> = {};
    for (const c of m.conditions) {
      values[c.id] = qr.filter((r) => r.condition === c.id).map((r) => r.value as number);
      const ci = meanConfidenceInterval(values[c.id]);
      cells[c.id] = { n: ci.n, mean: ci.mean, sd: ci.sd, ci95: [ci.lo, ci.hi] };
    }
    const a = values[focus.id];
    const b = values[reference.id];
    const w = a.length >= 2 && b.length >= 2 ? welchT(a, b) : null;
    const perSample = m.samples.flatMap((s) =>
      m.conditions.map((c) => {
        const v = qr.filter((r) => r.sampleId === s.id && r.condition === c.id).map((r) => r.value as number);
        return {
          sampleId: s.id,
          condition: c.id,
          n: v.length,
          mean: v.length ? v.reduce((x, y) => x + y, 0) / v.length : Number.NaN,
        };
      }),
    );
    return { question: q.id, label: q.short, cells, welch: w, perSample };
  });
  return { ...base, pairwise: null, likert };
}

const pct = (x: number) => (Number.isFinite(x) ? `${(100 * x).toFixed(1)}%` : 'n/a');
const num = (x: number, d = 2) => (Number.isFinite(x) ? x.toFixed(d) : 'n/a');
const pval = (p: number) => (!Number.isFinite(p) ? 'n/a' : p < 1e-4 ? p.toExponential(2) : p.toFixed(4));

/** Plain-text table of the results. */
export function analysisText(a: StudyAnalysis, dataNote: string): string {
  const lines: string[] = [];
  const sim = a.participants.simulated;
  lines.push(
    `Study ${a.study} (${a.design}): ${a.participants.finished} finished of ${a.participants.total} participants` +
      (sim ? `; ${sim} SIMULATED participants (dry run, not people)` : ''),
  );
  lines.push(dataNote);
  if (sim)
    lines.push(
      "Simulated answers follow the paper's reported preferences by construction: this checks the pipeline, not the models.",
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
  if (a.pairwise) {
    lines.push(
      '',
      `Share of choices for ${a.focus.label} over ${a.reference.label} (Wilson 95% CI, exact binomial test vs 50%)`,
    );
    lines.push(
      [
        'question'.padEnd(30),
        'k/n'.padStart(10),
        'share'.padStart(8),
        '95% CI'.padStart(18),
        'p'.padStart(10),
      ].join(' '),
    );
    for (const q of a.pairwise)
      lines.push(
        [
          q.label.padEnd(30),
          `${q.k}/${q.n}`.padStart(10),
          pct(q.share).padStart(8),
          `[${pct(q.ci95[0])} ${pct(q.ci95[1])}]`.padStart(18),
          pval(q.pValue).padStart(10),
        ].join(' '),
      );
    lines.push('Each answer is one observation, as in the paper; per-participant share sd:');
    lines.push(`  ${a.pairwise.map((q) => `${q.label} ${num(q.perParticipant.sdShare)}`).join(', ')}`);
    lines.push('', `Per sample, share for ${a.focus.label} (${a.pairwise.map((q) => q.label).join(' / ')}):`);
    for (const [i, ps] of a.pairwise[0].perSample.entries())
      lines.push(
        `  ${ps.sampleId.padEnd(10)} ${a.pairwise.map((q) => pct(q.perSample[i].share).padStart(7)).join(' ')}   n=${ps.n}`,
      );
  }
  if (a.likert) {
    const f = a.focus.id;
    const r = a.reference.id;
    lines.push(
      '',
      `5-point Likert: mean [t 95% CI] per condition, Welch's t-test ${a.focus.label} vs ${a.reference.label}`,
    );
    lines.push(
      [
        'question'.padEnd(30),
        a.focus.label.padStart(24),
        a.reference.label.padStart(24),
        't'.padStart(8),
        'df'.padStart(7),
        'p'.padStart(10),
      ].join(' '),
    );
    for (const q of a.likert) {
      const cell = (c: LikertCell) => `${num(c.mean)} [${num(c.ci95[0])} ${num(c.ci95[1])}] n=${c.n}`;
      lines.push(
        [
          q.label.padEnd(30),
          cell(q.cells[f]).padStart(24),
          cell(q.cells[r]).padStart(24),
          num(q.welch?.t ?? Number.NaN).padStart(8),
          num(q.welch?.df ?? Number.NaN, 1).padStart(7),
          pval(q.welch?.pValue ?? Number.NaN).padStart(10),
        ].join(' '),
      );
    }
    lines.push('', `Per clip, mean rating (${a.likert.map((q) => q.label).join(' / ')}):`);
    for (const [i, ps] of a.likert[0].perSample.entries()) {
      const cond = a.focus.id === ps.condition ? a.focus.label : a.reference.label;
      lines.push(
        `  ${ps.sampleId.padEnd(10)} ${cond.padEnd(18)} ${a.likert.map((q) => num(q.perSample[i].mean).padStart(5)).join(' ')}   n=${ps.n}`,
      );
    }
  }
  return lines.join('\n');
}

/**
 * Study 2 of the paper (section 4.2): CTPLHMM vs the recorded (human) motion, one clip per trial; each
 * participant sees each sample once, its condition counterbalanced by a Latin square; the 4 statements
 * rated on a 5-point Likert scale. Analysis: per question and condition the mean with a t-based 95%
 * interval and Welch's t-test between the two conditions (../shared/algorithms.md 5.5); the figure is
 * the paper's Fig. 2. Simulated participants rate the focus about 0.7 point below the reference, with
 * participant and answer noise.
 */
import type { TopLevelSpec } from 'vega-lite';
import { LIKERT_LABELS, QUESTIONS } from '../questions.ts';
import {
  conditionLabel,
  latinSquareStimulus,
  num,
  perSampleMeans,
  pval,
  type RatingCell,
  ratingCell,
  ratingSchema,
  ratingsByCondition,
  storeRating,
  type WelchResult,
  welchOrNull,
} from './common.ts';
import type { StudyDesign } from './design.ts';

export interface LikertQuestionResult {
  question: string;
  label: string;
  cells: Record<string, RatingCell>;
  /** Focus vs reference (the first two conditions). */
  welch: WelchResult | null;
  perSample: { sampleId: string; condition: string; n: number; mean: number }[];
}

const SIMULATED_MEAN: Record<'focus' | 'reference', Record<string, number>> = {
  focus: { naturalness: 3.0, synchronisation: 3.1, intensity: 2.9, interCorrelation: 3.0 },
  reference: { naturalness: 3.7, synchronisation: 3.6, intensity: 3.5, interCorrelation: 3.7 },
};

export const likert: StudyDesign<LikertQuestionResult[]> = {
  id: 'likert',
  label: '5-point Likert ratings of one clip at a time (paper study 2)',
  intro:
    'Each clip shows the character laughing. You rate four statements about its head and torso movements from 1 (strongly disagree) to 5 (strongly agree).',
  watchTarget: 'the clip',
  renderer: 'rating',
  conditions: [
    { id: 'ctplhmm', label: 'CTPLHMM', source: { kind: 'synthesized', model: 'ctplhmm' } },
    { id: 'human', label: 'Human (recorded)', source: { kind: 'recorded' } },
  ],
  stimuliPerTrial: 1,
  questions: QUESTIONS.map((q) => ({ id: q.id, short: q.short, text: q.likert })),
  scale: { points: 5, labels: [...LIKERT_LABELS] },
  patterns: (m) => m.conditions.length,
  trialStimuli: (m, i, pattern) => latinSquareStimulus(m, i, pattern),
  answerSchema: (_shown, m) => ratingSchema(m.likert?.points ?? 5),
  storeAnswer: storeRating,
  simulator(m, rng) {
    const offset = rng.normal(0, 0.45);
    const points = m.likert?.points ?? 5;
    return (t) => {
      const which = t.stimuli[0].condition === m.conditions[0].id ? 'focus' : 'reference';
      const answers: Record<string, number> = {};
      for (const q of m.questions) {
        const v = (SIMULATED_MEAN[which][q.id] ?? 3) + offset + rng.normal(0, 0.85);
        answers[q.id] = Math.max(1, Math.min(points, Math.round(v)));
      }
      return answers;
    };
  },
  analyze(m, rows) {
    const [focus, reference] = m.conditions;
    return m.questions.map((q): LikertQuestionResult => {
      const values = ratingsByCondition(m, rows, q.id);
      const cells: Record<string, RatingCell> = {};
      for (const c of m.conditions) cells[c.id] = ratingCell(values[c.id]);
      return {
        question: q.id,
        label: q.short,
        cells,
        welch: welchOrNull(values[focus.id], values[reference.id]),
        perSample: perSampleMeans(m, rows, q.id),
      };
    });
  },
  report(res, m) {
    const [focus, reference] = m.conditions;
    const lines = [
      `${m.likert?.points ?? 5}-point Likert: mean [t 95% CI] per condition, Welch's t-test ${focus.label} vs ${reference.label}`,
      [
        'question'.padEnd(30),
        focus.label.padStart(24),
        reference.label.padStart(24),
        't'.padStart(8),
        'df'.padStart(7),
        'p'.padStart(10),
      ].join(' '),
    ];
    const cell = (c: RatingCell) => `${num(c.mean)} [${num(c.ci95[0])} ${num(c.ci95[1])}] n=${c.n}`;
    for (const q of res)
      lines.push(
        [
          q.label.padEnd(30),
          cell(q.cells[focus.id]).padStart(24),
          cell(q.cells[reference.id]).padStart(24),
          num(q.welch?.t ?? Number.NaN).padStart(8),
          num(q.welch?.df ?? Number.NaN, 1).padStart(7),
          pval(q.welch?.pValue ?? Number.NaN).padStart(10),
        ].join(' '),
      );
    lines.push('', `Per clip, mean rating (${res.map((q) => q.label).join(' / ')}):`);
    for (const [i, ps] of (res[0]?.perSample ?? []).entries())
      lines.push(
        `  ${ps.sampleId.padEnd(10)} ${conditionLabel(m, ps.condition).padEnd(18)} ${res.map((q) => num(q.perSample[i].mean).padStart(5)).join(' ')}   n=${ps.n}`,
      );
    return lines;
  },
  figure(res, m) {
    const conds = m.conditions.slice(0, 2);
    const rows = res.flatMap((q) =>
      conds.map((c) => ({
        question: q.label,
        condition: c.label,
        mean: q.cells[c.id].mean,
        lo: q.cells[c.id].ci95[0],
        hi: q.cells[c.id].ci95[1],
        label: `${q.cells[c.id].mean.toFixed(2)} (${q.cells[c.id].sd.toFixed(2)})`,
      })),
    );
    const stars = res
      .filter((q) => q.welch && q.welch.pValue < 0.05)
      .map((q) => ({ question: q.label, y: 5.35, star: '★ p < .05' }));
    const yTitle = 'mean rating (1-5) with 95% CI; label: mean (sd)';
    const y = { field: 'mean', type: 'quantitative', scale: { domain: [1, 5.5] }, title: yTitle } as const;
    return {
      width: 560,
      height: 280,
      layer: [
        {
          data: { values: rows },
          encoding: {
            x: {
              field: 'question',
              type: 'nominal',
              sort: null,
              title: null,
              axis: { labelAngle: 0, labelLimit: 200, labelExpr: "split(datum.label, ' ')" },
            },
            xOffset: { field: 'condition', type: 'nominal', sort: conds.map((c) => c.label) },
            color: {
              field: 'condition',
              type: 'nominal',
              sort: conds.map((c) => c.label),
              scale: { range: ['#1f77b4', '#9a9a9a'] },
              legend: { orient: 'bottom', title: null, labelLimit: 300 },
            },
          },
          layer: [
            { mark: { type: 'bar', clip: true }, encoding: { y, y2: { datum: 1 } } },
            {
              mark: { type: 'errorbar', ticks: true },
              encoding: {
                y: { field: 'lo', type: 'quantitative', title: yTitle },
                y2: { field: 'hi' },
                color: { value: 'black' },
              },
            },
            {
              mark: { type: 'text', dy: -8, fontSize: 9 },
              encoding: {
                y: { field: 'hi', type: 'quantitative', title: yTitle },
                text: { field: 'label' },
                color: { value: '#333' },
              },
            },
          ],
        },
        {
          data: { values: stars },
          mark: { type: 'text', fontSize: 11 },
          encoding: {
            x: { field: 'question', type: 'nominal', sort: null, title: null },
            y: { field: 'y', type: 'quantitative', title: yTitle },
            text: { field: 'star' },
          },
        },
      ],
    } as Omit<TopLevelSpec, 'title' | '$schema'>;
  },
};

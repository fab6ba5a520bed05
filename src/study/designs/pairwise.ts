/**
 * Study 1 of the paper (section 4.2): CTPLHMM vs TPLHMM side by side, left/right drawn per trial; the
 * participant picks the better animation on each of the 4 questions. Analysis: per question the share
 * of choices for the focus condition with its Wilson 95% interval (../shared/algorithms.md 5.4) and an
 * exact two-sided binomial test against 50%; per-sample and per-participant breakdowns. The figure
 * draws the paper's published intervals beside ours. Simulated participants prefer the focus at the
 * paper's interval midpoints, shifted per participant on the logit scale.
 */
import type { TopLevelSpec } from 'vega-lite';
import { binomialTestTwoSided } from '../../evaluation/stats/binomial.ts';
import { wilsonInterval } from '../../evaluation/stats/wilson.ts';
import { QUESTIONS } from '../questions.ts';
import { choiceSchema, mean, pct, pval, sd, storeChoice, num } from './common.ts';
import type { StudyDesign } from './design.ts';

export interface PairwiseQuestionResult {
  question: string;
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

/** The paper's 95% intervals for CTPLHMM preferred over TPLHMM (section 4.2). */
export const PAPER_PAIRWISE_CI: Record<string, [number, number]> = {
  naturalness: [0.66, 0.77],
  synchronisation: [0.6, 0.72],
  intensity: [0.58, 0.7],
  interCorrelation: [0.63, 0.74],
};

/** Simulated preference for the focus per question: the midpoints of the paper's intervals. */
const SIMULATED_P: Record<string, number> = Object.fromEntries(
  Object.entries(PAPER_PAIRWISE_CI).map(([q, [lo, hi]]) => [q, (lo + hi) / 2]),
);

export const pairwise: StudyDesign<PairwiseQuestionResult[]> = {
  id: 'pairwise',
  label: 'pairwise choice between two animations (paper study 1)',
  intro:
    'Each clip shows the same character twice, side by side, laughing to the same sound with two different body animations. You choose which of the two (A or B) is better on each question.',
  watchTarget: 'both animations',
  renderer: 'choice',
  conditions: [
    { id: 'ctplhmm', label: 'CTPLHMM', source: { kind: 'synthesized', model: 'ctplhmm' } },
    { id: 'tplhmm', label: 'TPLHMM', source: { kind: 'synthesized', model: 'tplhmm' } },
  ],
  stimuliPerTrial: 2,
  questions: QUESTIONS.map((q) => ({ id: q.id, short: q.short, text: q.pairwise })),
  scale: null,
  patterns: () => 1,
  trialStimuli(m, i, _pattern, rng) {
    const ids = m.samples[i].stimuli.map((st) => st.id);
    return rng.next() < 0.5 ? [ids[1], ids[0]] : ids;
  },
  answerSchema: (shown) => choiceSchema(shown),
  storeAnswer: storeChoice,
  simulator(m, rng) {
    const bias = rng.normal(0, 0.4);
    const focus = m.conditions[0].id;
    return (t) => {
      const answers: Record<string, string> = {};
      const focusId = t.stimuli.find((s) => s.condition === focus)!.id;
      const other = t.stimuli.find((s) => s.id !== focusId)!.id;
      for (const q of m.questions) {
        const p0 = SIMULATED_P[q.id] ?? 0.5;
        const p = 1 / (1 + Math.exp(-(Math.log(p0 / (1 - p0)) + bias)));
        answers[q.id] = rng.next() < p ? focusId : other;
      }
      return answers;
    };
  },
  analyze(m, rows) {
    const focus = m.conditions[0].id;
    return m.questions.map((q): PairwiseQuestionResult => {
      const qr = rows.filter((r) => r.question === q.id);
      const n = qr.length;
      const k = qr.filter((r) => r.condition === focus).length;
      const perSample = m.samples.map((s) => {
        const sr = qr.filter((r) => r.sampleId === s.id);
        const sk = sr.filter((r) => r.condition === focus).length;
        return { sampleId: s.id, n: sr.length, k: sk, share: sr.length ? sk / sr.length : Number.NaN };
      });
      const byP = new Map<number, number[]>();
      for (const r of qr) {
        const a = byP.get(r.participant) ?? [];
        a.push(r.condition === focus ? 1 : 0);
        byP.set(r.participant, a);
      }
      const shares = [...byP.values()].map(mean);
      return {
        question: q.id,
        label: q.short,
        n,
        k,
        share: n ? k / n : Number.NaN,
        ci95: n ? wilsonInterval(k, n) : [Number.NaN, Number.NaN],
        pValue: n ? binomialTestTwoSided(k, n, 0.5) : Number.NaN,
        perSample,
        perParticipant: { participants: shares.length, meanShare: mean(shares), sdShare: sd(shares) },
      };
    });
  },
  report(res, m) {
    const [focus, reference] = m.conditions;
    const lines = [
      `Share of choices for ${focus.label} over ${reference.label} (Wilson 95% CI, exact binomial test vs 50%)`,
      [
        'question'.padEnd(30),
        'k/n'.padStart(10),
        'share'.padStart(8),
        '95% CI'.padStart(18),
        'p'.padStart(10),
      ].join(' '),
    ];
    for (const q of res)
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
    lines.push(`  ${res.map((q) => `${q.label} ${num(q.perParticipant.sdShare)}`).join(', ')}`);
    lines.push('', `Per sample, share for ${focus.label} (${res.map((q) => q.label).join(' / ')}):`);
    for (const [i, ps] of (res[0]?.perSample ?? []).entries())
      lines.push(
        `  ${ps.sampleId.padEnd(10)} ${res.map((q) => pct(q.perSample[i].share).padStart(7)).join(' ')}   n=${ps.n}`,
      );
    return lines;
  },
  figure(res, m) {
    const [focus, reference] = m.conditions;
    const paperApplies = focus.id === 'ctplhmm' && reference.id === 'tplhmm';
    const rows = res.flatMap((q) => {
      const ours = { question: q.label, source: 'this study', share: q.share, lo: q.ci95[0], hi: q.ci95[1] };
      const p = PAPER_PAIRWISE_CI[q.question];
      return p && paperApplies
        ? [
            ours,
            {
              question: q.label,
              source: 'paper (interval only)',
              share: (p[0] + p[1]) / 2,
              lo: p[0],
              hi: p[1],
            },
          ]
        : [ours];
    });
    const xTitle = `share of choices for ${focus.label} over ${reference.label} (95% CI); dashed: no preference`;
    const enc = {
      y: { field: 'question', type: 'nominal', sort: null, title: null, axis: { labelLimit: 400 } },
      yOffset: { field: 'source', type: 'nominal', sort: ['this study', 'paper (interval only)'] },
      color: {
        field: 'source',
        type: 'nominal',
        sort: ['this study', 'paper (interval only)'],
        scale: { range: ['#1f77b4', '#aaaaaa'] },
        legend: { orient: 'bottom', title: null, labelLimit: 300 },
      },
    };
    return {
      width: 560,
      height: 240,
      layer: [
        {
          data: { values: rows },
          transform: [{ filter: "datum.source === 'this study'" }],
          mark: { type: 'bar', height: { band: 0.45 } },
          encoding: {
            ...enc,
            x: {
              field: 'share',
              type: 'quantitative',
              scale: { domain: [0, 1] },
              axis: { format: '%' },
              title: xTitle,
            },
          },
        },
        {
          data: { values: rows },
          mark: { type: 'errorbar', ticks: true, thickness: 2 },
          encoding: { ...enc, x: { field: 'lo', type: 'quantitative', title: xTitle }, x2: { field: 'hi' } },
        },
        {
          data: { values: [{ x: 0.5 }] },
          mark: { type: 'rule', strokeDash: [4, 3], color: 'black' },
          encoding: { x: { field: 'x', type: 'quantitative', title: xTitle } },
        },
      ],
    } as Omit<TopLevelSpec, 'title' | '$schema'>;
  },
};

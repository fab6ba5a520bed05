/**
 * Vega-Lite figures of a study, like the paper's: pairwise, the share preferring the focus condition per
 * question with its 95% interval (and the paper's published intervals beside it); Likert, the mean per
 * question and condition with 95% intervals, a star where Welch's p < .05 (the paper's Fig. 2).
 * DOM-free; the CLI renders them with src/report/plot.ts. The title says when participants were simulated.
 */
import type { TopLevelSpec } from 'vega-lite';
import type { StudyAnalysis } from './analysis.ts';

/** The paper's 95% intervals for CTPLHMM preferred over TPLHMM (section 4.2), in question order. */
export const PAPER_PAIRWISE_CI: Record<string, [number, number]> = {
  naturalness: [0.66, 0.77],
  synchronisation: [0.6, 0.72],
  intensity: [0.58, 0.7],
  interCorrelation: [0.63, 0.74],
};

export const SIMULATED_CAVEAT =
  "Simulated answers follow the paper's reported preferences by construction: this checks the pipeline, not the models.";

export function studyTitle(a: StudyAnalysis, dataNote: string): string[] {
  const who =
    a.participants.simulated > 0
      ? `SIMULATED participants (${a.participants.simulated} of ${a.participants.total}; dry run, not people)`
      : `${a.participants.total} participants`;
  const lines = [`Study "${a.study}" (${a.design}): ${who}`, dataNote];
  if (a.participants.simulated > 0) lines.push(SIMULATED_CAVEAT);
  return lines;
}

export function studyFigureSpec(a: StudyAnalysis, dataNote: string): TopLevelSpec {
  const title = { text: studyTitle(a, dataNote), anchor: 'start', fontSize: 12 } as const;
  if (a.pairwise) {
    const rows = a.pairwise.flatMap((q) => {
      const ours = { question: q.label, source: 'this study', share: q.share, lo: q.ci95[0], hi: q.ci95[1] };
      const p = PAPER_PAIRWISE_CI[q.question];
      return p && a.focus.id === 'ctplhmm' && a.reference.id === 'tplhmm'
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
    const xTitle = `share of choices for ${a.focus.label} over ${a.reference.label} (95% CI); dashed: no preference`;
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
      $schema: 'https://vega.github.io/schema/vega-lite/v6.json',
      title,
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
    } as TopLevelSpec;
  }
  const lk = a.likert ?? [];
  const conds = [a.focus, a.reference];
  const rows = lk.flatMap((q) =>
    conds.map((c) => ({
      question: q.label,
      condition: c.label,
      mean: q.cells[c.id].mean,
      lo: q.cells[c.id].ci95[0],
      hi: q.cells[c.id].ci95[1],
      label: `${q.cells[c.id].mean.toFixed(2)} (${q.cells[c.id].sd.toFixed(2)})`,
    })),
  );
  const stars = lk
    .filter((q) => q.welch && q.welch.pValue < 0.05)
    .map((q) => ({ question: q.label, y: 5.35, star: '★ p < .05' }));
  const yTitle = 'mean rating (1-5) with 95% CI; label: mean (sd)';
  const y = { field: 'mean', type: 'quantitative', scale: { domain: [1, 5.5] }, title: yTitle } as const;
  return {
    $schema: 'https://vega.github.io/schema/vega-lite/v6.json',
    title,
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
  } as TopLevelSpec;
}

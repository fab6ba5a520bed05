/**
 * Vega-Lite spec of the evaluation figure (DOM-free: the CLI renders it with src/report/node/plot.ts, the
 * page can hand it to vega-embed): Table 1 as bars with error bars beside the paper's figures (absent
 * with motionOnly), the laugh-motion figures against the done-when targets, and for a few test episodes the real and the three synthesized torso pitch curves over the phone
 * timeline. Every panel carries the data label (e.g. "measured on the simulated corpus").
 */
import { modelKindIds, modelKinds } from '../models/kinds/index.ts';
import type { TopLevelSpec } from 'vega-lite';
import type { EvaluationResult } from './evaluation-result.ts';
import { FEATURES } from './table1.ts';
import { FPS } from '../core/streams.ts';
import { phoneStripPanel } from '../report/phone-strip.ts';

const BASELINE_LABELS: [string, string][] = [
  ['still', 'still pose'],
  ['oscillator', 'oscillator'],
  ['otherEpisode', 'other episode'],
];
/** Figure labels: the model kinds' (registry order), then the baselines'. */
const systemLabels = (): Map<string, string> =>
  new Map([...modelKinds().map((k): [string, string] => [k.id, k.label]), ...BASELINE_LABELS]);
const systemLabel = (s: string): string => systemLabels().get(s) ?? s;

/** One colour and dash per curve (real motion and the three models), shared by every curve plot. */
const CURVES = ['real', 'LHMM', 'TPLHMM', 'CTPLHMM'];
const CURVE_COLOR = {
  field: 'curve',
  type: 'nominal',
  scale: { domain: CURVES, range: ['black', '#ff7f0e', '#2ca02c', '#1f77b4'] },
  legend: { orient: 'right', title: null },
} as const;
const CURVE_DASH = {
  field: 'curve',
  type: 'nominal',
  scale: {
    domain: CURVES,
    range: [
      [1, 0],
      [7, 3],
      [2, 2],
      [1, 0],
    ],
  },
  legend: null,
} as const;

export interface FigureOptions {
  /** e.g. "measured on the simulated corpus (seed 1)". */
  label: string;
  /** Which Table 1 (rule, output) to draw; default the first. */
  tableIndex?: number;
  /** Max points per curve. */
  maxPoints?: number;
}

function downsample(y: readonly number[], fps: number, max: number): { t: number; v: number }[] {
  const step = Math.max(1, Math.ceil(y.length / max));
  const out: { t: number; v: number }[] = [];
  for (let i = 0; i < y.length; i += step) out.push({ t: i / fps, v: y[i] });
  return out;
}

function table1Panel(r: EvaluationResult, t: EvaluationResult['table1'][number], label: string) {
  const bars: Record<string, unknown>[] = [];
  for (const [sys, tab] of Object.entries(t.systems)) {
    if (!tab) continue;
    for (const f of FEATURES) {
      const c = tab[f];
      bars.push({
        system: systemLabel(sys),
        feature: f,
        source:
          sys === 'otherEpisode'
            ? 'real, other episode (floor)'
            : sys === 'still' || sys === 'oscillator'
              ? 'baseline (ours)'
              : 'measured (ours)',
        slot: 'ours',
        mean: c.mean,
        lo: Math.max(0, c.mean - c.std),
        hi: c.mean + c.std,
      });
    }
  }
  for (const [sys, tab] of Object.entries(r.paper)) {
    for (const f of FEATURES) {
      const [m, s] = (tab as Record<string, readonly number[]>)[f];
      bars.push({
        system: systemLabel(sys),
        feature: f,
        source: 'paper (Table 1)',
        slot: 'paper',
        mean: m,
        lo: m - s,
        hi: m + s,
      });
    }
  }
  const colors = {
    domain: ['measured (ours)', 'paper (Table 1)', 'baseline (ours)', 'real, other episode (floor)'],
    range: ['#1f77b4', '#bbbbbb', '#d62728', '#2ca02c'],
  };
  const table: Record<string, unknown> = {
    title: {
      text: `Table 1: normalized errors, mean ± std over ${r.counts.episodes} test episodes (seeds ${r.settings.seeds.join(',')})`,
      subtitle: `${label}; PT rule "${t.rule}", synthesis output "${t.output}"; grey = the paper's figures (real mocap)`,
      anchor: 'start',
    },
    data: { values: bars },
    facet: {
      column: {
        field: 'feature',
        type: 'nominal',
        sort: [...FEATURES],
        title: null,
        header: { labelFontSize: 13 },
      },
    },
    spec: {
      width: 230,
      height: 190,
      layer: [
        {
          mark: { type: 'bar' },
          encoding: {
            x: {
              field: 'system',
              type: 'nominal',
              sort: [...systemLabels().values()],
              title: null,
              axis: { labelAngle: -30 },
            },
            xOffset: { field: 'slot', type: 'nominal', sort: ['ours', 'paper'] },
            y: { field: 'mean', type: 'quantitative', title: 'normalized error' },
            color: {
              field: 'source',
              type: 'nominal',
              scale: colors,
              legend: { orient: 'top', title: null, columns: 4, labelLimit: 260 },
            },
          },
        },
        {
          mark: { type: 'rule', color: 'black' },
          encoding: {
            x: { field: 'system', type: 'nominal', sort: [...systemLabels().values()] },
            xOffset: { field: 'slot', type: 'nominal', sort: ['ours', 'paper'] },
            y: { field: 'lo', type: 'quantitative' },
            y2: { field: 'hi' },
          },
        },
      ],
    },
    resolve: { scale: { y: 'independent' } },
  };
  return table;
}

/** Ratios below this are drawn at it (the still pose has ratio 0; the axis is logarithmic). */
const RATIO_FLOOR = 0.01;

/** The laugh-motion figures of one output mode: ratios on a log axis, correlations and pulse sync vs real. */
function laughPanel(r: EvaluationResult, output: string, label: string): Record<string, unknown>[] {
  const l = r.laugh.find((x) => x.output === output) ?? r.laugh[0];
  const v = r.verdict.find((x) => x.output === output) ?? r.verdict[0];
  if (!l || !v) return [];
  const streams = ['head_pitch', 'torso_pitch'];
  const ratios: Record<string, unknown>[] = [];
  const scores: Record<string, unknown>[] = [];
  for (const [sys, s] of Object.entries(l.systems)) {
    if (!s) continue;
    for (const st of streams) {
      const c = l.streams.indexOf(st);
      for (const [metric, val] of [
        ['sd ratio', s.sdRatio[c]],
        [`${l.band[0]}-${l.band[1]} Hz power ratio`, s.bandPowerRatio[c]],
      ] as const) {
        ratios.push({
          system: systemLabel(sys),
          panel: `${metric}, ${st}`,
          value: Math.max(RATIO_FLOOR, Number.isFinite(val) ? val : RATIO_FLOOR),
          shown: Number.isFinite(val) ? val.toFixed(2) : '-',
          base: 1,
        });
      }
    }
    const metrics: [string, number, number][] = [
      ['energy~torso pitch vel. peak r', s.energyTorso.r, l.real.energyTorso.r],
      ['head~torso pitch vel. peak r', s.headTorso[0].r, l.real.headTorso[0].r],
      [
        `pulse sync excess, ${s.pulseSync.polarity} (hit - chance)`,
        s.pulseSync.excess,
        l.real.pulseSync[s.pulseSync.polarity].excess,
      ],
    ];
    for (const [panel, value, real] of metrics)
      scores.push({ system: systemLabel(sys), panel, value: Number.isFinite(value) ? value : 0, real });
  }
  const sysAxis = {
    field: 'system',
    type: 'nominal',
    sort: [...systemLabels().values()],
    title: null,
    axis: { labelAngle: -30 },
  };
  const band = [{ y: v.criteria.ratioRange[0], y2: v.criteria.ratioRange[1] }];
  const ratioPanel = {
    data: { values: ratios },
    facet: { column: { field: 'panel', type: 'nominal', title: null, sort: null } },
    spec: {
      width: 150,
      height: 160,
      layer: [
        {
          data: { values: band },
          mark: { type: 'rect', color: '#2ca02c', opacity: 0.12 },
          encoding: { y: { field: 'y', type: 'quantitative' }, y2: { field: 'y2' } },
        },
        {
          mark: { type: 'bar', color: '#1f77b4' },
          encoding: {
            x: sysAxis,
            y: {
              field: 'value',
              type: 'quantitative',
              scale: { type: 'log', domain: [RATIO_FLOOR, 10] },
              title: 'system / real (log)',
            },
            // Bars grow from 1 (= real): a log axis has no zero.
            y2: { field: 'base' },
            tooltip: [{ field: 'shown' }],
          },
        },
        {
          data: { values: [{ y: 1 }] },
          mark: { type: 'rule', color: 'black' },
          encoding: { y: { field: 'y', type: 'quantitative' } },
        },
      ],
    },
  };
  const scorePanel = {
    data: { values: scores },
    facet: { column: { field: 'panel', type: 'nominal', title: null, sort: null } },
    spec: {
      width: 150,
      height: 160,
      layer: [
        {
          mark: { type: 'bar', color: '#1f77b4' },
          encoding: {
            x: sysAxis,
            y: { field: 'value', type: 'quantitative', title: 'value (black line = real)' },
          },
        },
        {
          mark: { type: 'rule', color: 'black', strokeWidth: 2 },
          encoding: { y: { aggregate: 'mean', field: 'real', type: 'quantitative' } },
        },
      ],
    },
    resolve: { scale: { y: 'independent' } },
  };
  const chosen = v.models.map((m) => systemLabel(m)).join(', ');
  return [
    {
      title: {
        text: `Does the body laugh? Output "${l.output}", pooled over ${r.counts.episodes} test episodes; verdict for ${chosen}: ${v.pass ? 'PASS' : 'FAIL'}`,
        subtitle: `${label}; green band = target [${v.criteria.ratioRange.join(', ')}]; ratios below ${RATIO_FLOOR} drawn at ${RATIO_FLOOR} (still pose = 0)`,
        anchor: 'start',
      },
      vconcat: [ratioPanel, scorePanel],
      spacing: 12,
    },
  ];
}

export function evaluationFigureSpec(r: EvaluationResult, opts: FigureOptions): TopLevelSpec {
  const t = r.table1[opts.tableIndex ?? 0];
  const output = t?.output ?? r.settings.outputs[0];
  const table = t ? [table1Panel(r, t, opts.label)] : [];
  const laugh = laughPanel(r, output, opts.label);
  const max = opts.maxPoints ?? 600;
  const curves = r.figures.map((fig) => {
    const stream = 0; // torso_pitch
    const dur = fig.real[stream].length / fig.fps;
    const values: Record<string, unknown>[] = [];
    for (const p of downsample(fig.real[stream], fig.fps, max)) values.push({ ...p, curve: 'real' });
    for (const [m, s] of Object.entries(fig.synth)) {
      if (!s) continue;
      for (const p of downsample(s[stream], fig.fps, max)) values.push({ ...p, curve: systemLabel(m) });
    }
    const phones = fig.phones.map((p) => ({
      start: p.start,
      end: p.end,
      label: p.label === 'sil' ? '' : p.label,
      kind: p.label === 'sil' ? 'silence' : p.intensity === 'high' ? 'high' : 'low',
    }));
    const x = { field: 't', type: 'quantitative', title: 'time (s)', scale: { domain: [0, dur] } };
    return {
      title: {
        text: `Episode ${fig.id}: ${fig.streams[stream]} (deg), real vs synthesized (seed ${r.settings.seeds[0]}, ${r.settings.outputs[0]})`,
        subtitle: opts.label,
        anchor: 'start',
      },
      resolve: { scale: { color: 'independent', x: 'shared' }, legend: { color: 'independent' } },
      spacing: 4,
      vconcat: [
        {
          width: 800,
          height: 150,
          data: { values },
          mark: { type: 'line', strokeWidth: 1.3 },
          encoding: {
            x,
            y: { field: 'v', type: 'quantitative', title: 'deg' },
            color: CURVE_COLOR,
            strokeWidth: { condition: { test: "datum.curve === 'real'", value: 2.2 }, value: 1.3 },
            strokeDash: CURVE_DASH,
          },
        },
        phoneStripPanel({
          width: 800,
          height: 26,
          values: phones,
          title: 'phones (darker = high intensity)',
          scale: { domain: [0, dur] },
          color: {
            field: 'kind',
            type: 'nominal',
            scale: { domain: ['silence', 'low', 'high'], range: ['#eeeeee', '#9ecae1', '#3182bd'] },
            legend: null,
          },
        }),
      ],
    };
  });

  // Lagged correlations (beyond the paper), for the output mode of the drawn table.
  const beyond = r.beyond.find((b) => b.output === output) ?? r.beyond[0];
  const corrPanels = beyond
    ? [
        {
          title: 'audio energy vs torso pitch velocity',
          get: (x: { energyTorso: { curve: number[] } }) => x.energyTorso.curve,
        },
        {
          title: 'head vs torso pitch velocity',
          get: (x: { headTorso: { curve: number[] }[] }) => x.headTorso[0].curve,
        },
      ].map((panel) => {
        const values: Record<string, unknown>[] = [];
        const fps = r.figures[0]?.fps ?? FPS;
        const push = (curve: number[], name: string) => {
          const maxLag = (curve.length - 1) / 2;
          for (const [i, v] of curve.entries()) values.push({ lag: (i - maxLag) / fps, r: v, curve: name });
        };
        push(panel.get(beyond.real as never), 'real');
        for (const m of modelKindIds()) {
          const sys = beyond.systems[m];
          if (sys) push(panel.get(sys as never), systemLabel(m));
        }
        return {
          width: 370,
          height: 150,
          title: { text: panel.title, fontSize: 12 },
          data: { values },
          mark: { type: 'line', strokeWidth: 1.5 },
          encoding: {
            x: { field: 'lag', type: 'quantitative', title: 'lag (s): > 0 = second signal follows' },
            y: { field: 'r', type: 'quantitative', title: 'correlation r' },
            color: CURVE_COLOR,
            strokeDash: CURVE_DASH,
          },
        };
      })
    : [];
  const corr = corrPanels.length
    ? [
        {
          title: {
            text: `Lagged correlations pooled over the test episodes (beyond the paper; output "${beyond.output}", mean over seeds)`,
            subtitle: opts.label,
            anchor: 'start',
          },
          hconcat: corrPanels,
          resolve: { scale: { color: 'shared' } },
        },
      ]
    : [];

  return {
    $schema: 'https://vega.github.io/schema/vega-lite/v6.json',
    background: 'white',
    config: { font: 'DejaVu Sans', title: { fontSize: 14, subtitleFontSize: 11 }, view: { stroke: null } },
    vconcat: [...table, ...laugh, ...corr, ...curves],
    spacing: 28,
    resolve: { scale: { color: 'independent' }, legend: { color: 'independent' } },
  } as unknown as TopLevelSpec;
}

/**
 * `tsx src/cli/plot-synthesis.ts [--bundle models/default.json] [--corpus data/corpus] [--subject s3]
 *    [--episode ID] [--seconds 10] [--seed 1] [--streams head_pitch,...] [--out reports/synthesis-curves.png]`
 *
 * Looks at synthesis as a user would: the 6 angle curves of a held-out episode (subject s3 of the
 * SIMULATED corpus by default) beside the LHMM, TPLHMM and CTPLHMM curves synthesized (smooth output)
 * from that episode's phones and audio features, over the same window, with the phone boundaries drawn.
 * Prints per source and stream the largest frame-to-frame step (overall and at phone boundaries), the
 * longest flat stretch and the drift (mean of the last second minus the first), the things to look for.
 */
import { modelKindIds } from '../models/kinds/index.ts';
import { parseArgs } from 'node:util';
import { readFileSync } from 'node:fs';
import { extractFeatures } from '../analysis/features.ts';
import { listEpisodes, readEpisode } from '../corpus/node/corpus-reader.ts';
import { STREAMS } from '../core/streams.ts';
import type { AudioFeatures, Episode, PhoneSegment } from '../core/types.ts';
import { warnIfStale } from '../analysis/analysis-record.ts';
import { parseBundle } from '../models/bundle.ts';
import { FeatureCache } from '../models/node/feature-cache.ts';
import { PHONE_COLOUR_SCALE } from '../report/phone-colours.ts';
import { type TopLevelSpec, writePlot } from '../report/node/plot.ts';
import { synthesize } from '../synthesis/synthesize.ts';
import { phoneStripPanel } from '../report/phone-strip.ts';

const { values: args } = parseArgs({
  options: {
    bundle: { type: 'string', default: 'models/default.json' },
    corpus: { type: 'string', default: 'data/corpus' },
    subject: { type: 'string', default: 's3' },
    episode: { type: 'string' },
    seconds: { type: 'string', default: '10' },
    seed: { type: 'string', default: '1' },
    out: { type: 'string', default: 'reports/synthesis-curves.png' },
    /** Plot only these streams (comma-separated names), e.g. to zoom in. */
    streams: { type: 'string' },
  },
});

const seconds = Number(args.seconds);
const shown: string[] = args.streams ? args.streams.split(',') : [...STREAMS];
const seed = Number(args.seed);
const bundle = parseBundle(readFileSync(args.bundle!, 'utf8'), args.bundle!, { onWarning: warnIfStale });
const fps = bundle.fps;
const simulated = (() => {
  try {
    return JSON.parse(readFileSync(`${args.corpus}/corpus.json`, 'utf8')).simulated === true;
  } catch {
    return false;
  }
})();

/** The window of `seconds` with the most laughing (non-silence) time, on a 0.5 s grid. */
function bestWindow(ep: Episode, len: number): number {
  const dur = ep.motion.streams[0].length / ep.motion.fps;
  let best = 0;
  let bestLaugh = -1;
  for (let a = 0; a + len <= dur + 1e-9; a += 0.5) {
    let laugh = 0;
    for (const p of ep.phones)
      if (p.label !== 'sil') laugh += Math.max(0, Math.min(p.end, a + len) - Math.max(p.start, a));
    if (laugh > bestLaugh) {
      bestLaugh = laugh;
      best = a;
    }
  }
  return best;
}

const refs = await listEpisodes(args.corpus!, { subjects: [args.subject!] });
if (refs.length === 0) throw new Error(`no episodes for subject ${args.subject} in ${args.corpus}`);
// Default: the episode with the most laughing time.
const episodes = args.episode ? refs.filter((r) => r.id === args.episode) : refs;
if (episodes.length === 0) throw new Error(`episode ${args.episode} not found`);
let ep: Episode | null = null;
let epLaugh = -1;
for (const ref of episodes.slice(0, 40)) {
  const e = await readEpisode(ref);
  const laugh = e.phones.reduce((a, p) => a + (p.label !== 'sil' ? p.end - p.start : 0), 0);
  if (laugh > epLaugh) {
    ep = e;
    epLaugh = laugh;
  }
}
if (!ep) throw new Error('no episode');
const cache = new FeatureCache('data/cache/features');
let features: AudioFeatures | null = cache.get(ep);
if (!features) {
  features = extractFeatures(ep.audio);
  cache.set(ep, features);
}

// Synthesize the whole episode (as the app would), then show one window of it.
const phones: PhoneSegment[] = ep.phones;
// A subject the bundle was trained on is in-sample: say so rather than call it held out.
const role = bundle.provenance.trainingSubjects.includes(ep.subject) ? 'in-sample' : 'held-out';
const sources: { name: string; streams: Float64Array[] }[] = [
  { name: simulated ? `corpus (SIMULATED) ${role}` : `corpus ${role}`, streams: ep.motion.streams },
];
for (const model of modelKindIds())
  sources.push({ name: model, streams: synthesize(bundle, { phones, features }, { model, seed }).streams });

const a0 = bestWindow(ep, seconds);
const f0 = Math.round(a0 * fps);
const f1 = Math.min(f0 + Math.round(seconds * fps), ...sources.map((s) => s.streams[0].length));
const boundaries = new Set<number>();
for (const p of phones)
  for (const t of [p.start, p.end]) {
    const k = Math.round(t * fps);
    if (k > f0 && k < f1) boundaries.add(k);
  }

// Figures a reader can check against the picture.
console.log(
  `${ep.subject}/${ep.id}${simulated ? ' (SIMULATED corpus)' : ''}: window ${a0.toFixed(1)}-${(f1 / fps).toFixed(1)} s, ${boundaries.size} phone boundaries, seed ${seed}`,
);
console.log('source        stream        range  maxStep  maxStep@bound  flatMax(s)  drift');
for (const s of sources)
  for (let c = 0; c < STREAMS.length; c++) {
    const y = s.streams[c];
    let lo = Number.POSITIVE_INFINITY;
    let hi = Number.NEGATIVE_INFINITY;
    let maxStep = 0;
    let maxB = 0;
    let flat = 0;
    let run = 0;
    for (let t = f0; t < f1; t++) {
      lo = Math.min(lo, y[t]);
      hi = Math.max(hi, y[t]);
      if (t === f0) continue;
      const d = Math.abs(y[t] - y[t - 1]);
      maxStep = Math.max(maxStep, d);
      if (boundaries.has(t)) maxB = Math.max(maxB, d);
      run = d < 1e-3 ? run + 1 : 0;
      flat = Math.max(flat, run);
    }
    const mean = (a: number, b: number) => {
      let m = 0;
      for (let t = a; t < b; t++) m += y[t];
      return m / (b - a);
    };
    const drift = mean(f1 - fps, f1) - mean(f0, f0 + fps);
    console.log(
      `${s.name.slice(0, 12).padEnd(13)} ${STREAMS[c].padEnd(12)} ${(hi - lo).toFixed(2).padStart(6)} ${maxStep.toFixed(3).padStart(8)} ${maxB.toFixed(3).padStart(14)} ${(flat / fps).toFixed(2).padStart(11)} ${drift.toFixed(2).padStart(6)}`,
    );
  }

const rows: { t: number; source: string; deg: number }[][] = STREAMS.map(() => []);
for (const s of sources)
  for (let c = 0; c < STREAMS.length; c++)
    for (let t = f0; t < f1; t++) rows[c].push({ t: t / fps, source: s.name, deg: s.streams[c][t] });
const x = {
  field: 't',
  type: 'quantitative',
  title: 'time (s)',
  scale: { domain: [f0 / fps, f1 / fps], nice: false },
} as const;
const phoneBars = phones
  .filter((p) => p.end * fps > f0 && p.start * fps < f1)
  .map((p) => ({
    start: Math.max(p.start, f0 / fps),
    end: Math.min(p.end, f1 / fps),
    phone: p.label,
    high: p.intensity === 'high',
  }));
const rules = [...boundaries].map((k) => ({ t: k / fps }));
const sourceNames = sources.map((s) => s.name);
const colours = ['#222222', '#1f77b4', '#2ca02c', '#d62728'];
const streamPanel = (c: number) => ({
  data: { values: rows[c] },
  facet: {
    row: {
      field: 'source',
      type: 'nominal',
      sort: sourceNames,
      // The angle's name once per panel (a y title per 58 px row would run into the rows above and below).
      title: `${STREAMS[c]} (deg)`,
      header: {
        labelAngle: 0,
        labelAlign: 'left',
        labelFontSize: 10,
        titleFontSize: 12,
        titleFontWeight: 'bold',
      },
    },
  },
  spec: {
    width: 1000,
    height: 58,
    layer: [
      {
        data: { values: rules },
        mark: { type: 'rule', color: '#ddd', strokeWidth: 0.7 },
        encoding: { x: { ...x, title: null } },
      },
      {
        mark: { type: 'line', strokeWidth: 1 },
        encoding: {
          x: { ...x, title: null },
          y: { field: 'deg', type: 'quantitative', title: null, scale: { zero: false } },
          color: {
            field: 'source',
            type: 'nominal',
            scale: { domain: sourceNames, range: colours },
            legend: null,
          },
        },
      },
    ],
  },
  resolve: { scale: { y: 'shared' } },
});
const spec = {
  $schema: 'https://vega.github.io/schema/vega-lite/v6.json',
  title: {
    text: `Synthesized smooth curves (seed ${seed}) vs ${sourceNames[0]}: ${ep.subject}/${ep.id}, ${((f1 - f0) / fps).toFixed(0)} s`,
    subtitle: `bundle ${args.bundle}; grey rules: phone boundaries; rows per angle: ${sourceNames.join(', ')}`,
    anchor: 'start',
  },
  config: { font: 'DejaVu Sans', view: { stroke: '#eee' } },
  resolve: { scale: { color: 'independent' } },
  vconcat: [
    phoneStripPanel({
      width: 1000,
      height: 16,
      values: phoneBars,
      title: null,
      scale: { domain: x.scale.domain, nice: false },
      color: {
        field: 'phone',
        type: 'nominal',
        scale: PHONE_COLOUR_SCALE,
        legend: { orient: 'top', columns: 12, title: null },
      },
      opacity: { condition: { test: 'datum.high', value: 1 }, value: 0.45 },
    }),
    ...STREAMS.flatMap((name, c) => (shown.includes(name) ? [streamPanel(c)] : [])),
  ],
} as unknown as TopLevelSpec;
console.log(`wrote ${await writePlot(spec, args.out!)}`);

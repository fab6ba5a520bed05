/**
 * The console report of an evaluation: Table 1 in the paper's layout, dependency, beyond-the-paper
 * metrics, the laugh-motion figures and the done-when verdict.
 */
import { modelKindIds, modelKinds } from '../models/kinds/index.ts';
import type { EvaluationResult, SystemName } from './evaluation-result.ts';
import { MOTION_BANDS, POLARITIES, type PulseSyncResult, scoredPolarity } from './laugh-metrics.ts';
import type { LaughVerdict } from './laugh-verdict.ts';

/** The model kinds in registry order, then the baselines. */
const order = (): SystemName[] => [...modelKindIds(), 'still', 'oscillator', 'otherEpisode'];
const sgn = (v: number) => (v >= 0 ? '+' : '');
const peakText = (p: { r: number; lagSeconds: number }) =>
  `${sgn(p.r)}${f2(p.r)} @ ${sgn(p.lagSeconds)}${p.lagSeconds.toFixed(3)}`;
import { FEATURES } from './table1.ts';

const BASELINE_NAMES: Record<string, string> = {
  still: 'still pose',
  oscillator: 'oscillator',
  otherEpisode: 'other ep.',
};
/** A system's name in the tables: the model kind's label or the baseline's name. */
const name = (s: SystemName): string => modelKinds().find((k) => k.id === s)?.label ?? BASELINE_NAMES[s] ?? s;

const f2 = (v: number) => (Number.isFinite(v) ? v.toFixed(2) : '  - ');
const f3 = (v: number) => (Number.isFinite(v) ? v.toFixed(3) : '  -  ');
const pad = (s: string, n: number) => (s.length >= n ? s : s + ' '.repeat(n - s.length));
const fp = (p: number) => (!Number.isFinite(p) ? '-' : p < 1e-4 ? p.toExponential(1) : p.toFixed(4));

export function formatReport(r: EvaluationResult, label: string): string {
  const out: string[] = [];
  const seeds = r.settings.seeds.join(',');
  out.push(`Objective evaluation (paper section 4.1) - ${label}`);
  out.push(
    `${r.counts.episodes} test episodes, ${r.counts.frames} frames, ${r.counts.realizations} phone realizations ` +
      `(${r.counts.extendedToWindow} shorter than ${r.settings.window.minSeconds} s analysed with context, ` +
      `${r.counts.skipped} skipped); seeds ${seeds}`,
  );
  out.push(`baselines (still pose, oscillator): pose, frequency and amplitude of ${r.baselineSource}`);
  if (r.settings.motionOnly) out.push('motion only: Table 1 and the stream dependency were not computed');
  for (const t of r.table1) {
    out.push('');
    out.push(
      `Table 1 - PT rule "${t.rule}", synthesis output "${t.output}": normalized error, mean (std) over episodes, ` +
        `averaged over ${t.systems.lhmm?.frequency.perSeed.length ?? r.settings.seeds.length} seed(s); [seed spread: min-max of the per-seed means]`,
    );
    out.push(
      `${pad('Model', 12)}${FEATURES.map((f) => pad(f, 27)).join('')}| paper: frequency  amplitude    energy`,
    );
    for (const [sys, tab] of Object.entries(t.systems) as [
      SystemName,
      NonNullable<(typeof t.systems)[SystemName]>,
    ][]) {
      const cells = FEATURES.map((f) => {
        const c = tab[f];
        const spread = c.perSeed.length > 1 ? ` [${f2(c.seedMin)}-${f2(c.seedMax)}]` : '';
        return pad(`${f2(c.mean)} (${f3(c.std)})${spread}`, 27);
      }).join('');
      const paper = (r.paper as Record<string, Record<string, readonly number[]>>)[sys];
      const ptxt = paper
        ? FEATURES.map((f) => `${paper[f][0].toFixed(2)} (${paper[f][1].toFixed(3)})`).join(' ')
        : '';
      out.push(`${pad(name(sys), 12)}${cells}| ${ptxt}`);
    }
    const cmp = t.comparisons
      .filter((c) => c.a !== 'oscillator')
      .map(
        (c) =>
          `${name(c.a)}-${name(c.b)} ${c.feature} ${c.paired.meanDifference >= 0 ? '+' : ''}${f3(c.paired.meanDifference)} (paired p ${fp(c.paired.pValue)})`,
      );
    out.push(`  differences per episode: ${cmp.join('; ')}`);
  }
  const dep = r.dependency;
  if (dep) {
    const d = dep.real.summary;
    out.push('');
    out.push('Dependency between streams (LHMM states, real test-subject motion):');
    out.push(
      `  ${d.generatorsTested} generators, ${d.pairs} stream pairs: chi-square p < 0.001 for ${d.dependentChi2}/${d.pairs}; ` +
        `circular-shift permutation p <= ${fp(1 / (r.settings.permutations + 1))} for ${d.dependentPermMin}/${d.permutationsTested}, ` +
        `p < 0.01 for ${d.dependentPerm01}/${d.permutationsTested}; segment-shuffle p < 0.01 for ${d.dependentSegmentShuffle01}/${d.segmentShuffleTested}`,
    );
    out.push(
      `  normalized MI I(X;Y)/H(X): ${f3(d.nmiMin)}-${f3(d.nmiMax)} (median ${f3(d.nmiMedian)}; null median ${f3(d.nullNmiMedian)}); ` +
        `Cramer's V median ${f3(d.cramersVMedian)}   [paper: all pairs p < 0.001, NMI 0.17-0.22]`,
    );
    for (const [m, s] of Object.entries(dep.synthetic)) {
      if (!s) continue;
      out.push(
        `  synthesized by ${pad(name(m as SystemName), 8)}: chi-square p < 0.001 ${s.dependentChi2}/${s.pairs}, perm p < 0.01 ` +
          `${s.dependentPerm01}/${s.permutationsTested}, segment-shuffle p < 0.01 ${s.dependentSegmentShuffle01}/${s.segmentShuffleTested}, NMI ${f3(s.nmiMin)}-${f3(s.nmiMax)} (median ${f3(s.nmiMedian)}, null ${f3(s.nullNmiMedian)})`,
      );
    }
  }
  for (const b of r.beyond) {
    out.push('');
    out.push(`Beyond the paper (output "${b.output}"; lower is closer to the real motion):`);
    out.push(
      `${pad('System', 12)}${pad('LSD dB', 10)}${pad('W1 vel/sd', 11)}${pad('W1 acc/sd', 11)}${pad('energy~torso', 14)}${pad('head~torso', 12)}| energy~torso peak   head~torso pitch peak`,
    );
    for (const [sys, s] of Object.entries(b.systems) as [
      SystemName,
      NonNullable<(typeof b.systems)[SystemName]>,
    ][]) {
      out.push(
        `${pad(name(sys), 12)}${pad(f2(s.lsdMean), 10)}${pad(f3(s.w1VelocityRelMean), 11)}${pad(f3(s.w1AccelerationRelMean), 11)}` +
          `${pad(f3(s.energyTorso.rmsToReal), 14)}${pad(f3(s.headTorsoRmsMean), 12)}| r ${f2(s.energyTorso.peakR)} at ${s.energyTorso.peakLagSeconds.toFixed(3)} s   ` +
          `r ${f2(s.headTorso[0].peakR)} at ${s.headTorso[0].peakLagSeconds.toFixed(3)} s`,
      );
    }
    out.push(
      `${pad('real', 12)}${pad('', 58)}| r ${f2(b.real.energyTorso.peakR)} at ${b.real.energyTorso.peakLagSeconds.toFixed(3)} s   ` +
        `r ${f2(b.real.headTorso[0].peakR)} at ${b.real.headTorso[0].peakLagSeconds.toFixed(3)} s`,
    );
  }
  out.push(...laughLines(r, label));
  for (const v of r.verdict) out.push(...verdictLines(v, label));
  const dg = r.diagnostics;
  out.push('');
  out.push('Diagnostics (per stream: ' + dg.streams.join(', ') + '):');
  out.push(`  real std (deg)                       ${dg.realStd.map(f2).join('  ')}`);
  out.push(
    `  real RMS of the modelled signal      ${dg.realShakeStd.map(f2).join('  ')}   (${dg.modelledSignal})`,
  );
  out.push(`  LHMM state-mean gap (median, deg)    ${dg.lhmmStateGap.map(f2).join('  ')}`);
  for (const [m, v] of Object.entries(dg.stateChangesPerSecond)) {
    if (v) out.push(`  ${pad(`${name(m as SystemName)} state changes/s`, 37)}${v.map(f2).join('  ')}`);
  }
  out.push('');
  out.push('Can each metric tell the baselines from the models?');
  for (const x of r.discrimination)
    out.push(`  ${pad(`${x.metric} (${x.output})`, 42)} ${x.separates ? 'yes' : 'NO'}: ${x.note}`);
  out.push('');
  out.push(
    `timings: ${Object.entries(r.timings)
      .map(([k, v]) => `${k} ${v.toFixed(1)} s`)
      .join(', ')}`,
  );
  return out.join('\n');
}

/** Where the power lies, by band, in the pitch streams: what a model makes instead of what it misses. */
function bandSplitLines(l: EvaluationResult['laugh'][number], present: readonly SystemName[]): string[] {
  const shown = ['head_pitch', 'torso_pitch'].map((n) => l.streams.indexOf(n)).filter((c) => c >= 0);
  const bands = MOTION_BANDS.map(([lo, hi]) => `${lo}-${hi}`);
  const cells = (v: readonly number[][], fmt: (x: number) => string) =>
    shown.map((c) => v[c].map((x) => pad(fmt(x), 9)).join('')).join('  ');
  return [
    `  Welch power by band (Hz), ${shown.map((c) => l.streams[c]).join(' | ')}: system / real`,
    `  ${pad('', 14)}${shown.map(() => bands.map((b) => pad(b, 9)).join('')).join('  ')}`,
    `  ${pad('real (deg^2)', 14)}${cells(l.real.bandSplit, f3)}`,
    ...present.map((s) => `  ${pad(name(s), 14)}${cells(l.systems[s]!.bandSplitRatio, f2)}`),
  ];
}

function laughLines(r: EvaluationResult, label: string): string[] {
  const out: string[] = [];
  for (const l of r.laugh) {
    const present = order().filter((s) => l.systems[s]);
    const row = (name: string, v: readonly number[], fmt = f2) =>
      `  ${pad(name, 14)}${v.map((x) => pad(fmt(x), 12)).join('')}`;
    out.push('');
    out.push(
      `Laugh motion (output "${l.output}", pooled over the test episodes, mean over seeds) - ${label}`,
    );
    out.push(`  ${pad('', 14)}${l.streams.map((s) => pad(s, 12)).join('')}`);
    out.push('  sd, each episode around its own mean: system / real');
    out.push(row('real (deg)', l.real.sd));
    for (const s of present) out.push(row(name(s), l.systems[s]!.sdRatio));
    out.push(`  ${l.band[0]}-${l.band[1]} Hz Welch band power (laugh-pulse band): system / real`);
    out.push(row('real (deg^2)', l.real.bandPower, f3));
    for (const s of present) out.push(row(name(s), l.systems[s]!.bandPowerRatio));
    out.push(...bandSplitLines(l, present));
    out.push(
      `  peak lagged correlation within +-${l.peakLagSeconds} s, r @ lag (s): energy>0 = torso follows energy; head~torso >0 = head follows torso`,
    );
    out.push(
      `  ${pad('', 14)}${pad('energy~torso_pitch vel', 24)}${pad('head~torso pitch vel', 22)}${pad('yaw', 18)}roll`,
    );
    const corrRow = (
      name: string,
      e: { r: number; lagSeconds: number },
      h: { r: number; lagSeconds: number }[],
    ) =>
      `  ${pad(name, 14)}${pad(peakText(e), 24)}${pad(peakText(h[0]), 22)}${pad(peakText(h[1]), 18)}${peakText(h[2])}`;
    out.push(corrRow('real', l.real.energyTorso, l.real.headTorso));
    for (const s of present) out.push(corrRow(name(s), l.systems[s]!.energyTorso, l.systems[s]!.headTorso));
    const ps = l.real.pulseSync;
    const scored = scoredPolarity(ps);
    out.push(
      `  laugh-pulse sync over ${ps.onsets} vowel onsets: share with a torso-pitch velocity peak (72 ms moving average, ` +
        `> 0.5 episode sd) within +-60 ms; chance = onsets circularly shifted (${r.settings.pulseShifts} shifts); ` +
        `hit / chance / excess = hit - chance per polarity; scored: ${scored} (larger real excess)`,
    );
    out.push(
      `  ${pad('', 14)}${POLARITIES.map((p) => pad(p === 'any' ? 'any (|v| peaks)' : p, 27)).join('')}`,
    );
    const syncRow = (name: string, p: PulseSyncResult) =>
      `  ${pad(name, 14)}${POLARITIES.map((k) => pad(`${f3(p[k].hitRate)} ${f3(p[k].chanceRate)} ${sgn(p[k].excess)}${f3(p[k].excess)}`, 27)).join('')}`;
    out.push(syncRow('real', ps));
    for (const s of present) out.push(syncRow(name(s), l.systems[s]!.pulseSync));
  }
  return out;
}

/** The done-when block: metric | real | models | still | oscillator | pass. */
function verdictLines(v: LaughVerdict, label: string): string[] {
  const out: string[] = [];
  const cols: SystemName[] = [...modelKindIds(), 'still', 'oscillator'];
  const chosen = v.models.map((m) => name(m)).join(', ');
  out.push('');
  out.push(`Done-when verdict (output "${v.output}"; targets for ${chosen}) - ${label}`);
  const c = v.criteria;
  out.push(
    `  targets: ratios in [${c.ratioRange.join(', ')}]; correlations of the real sign within ${c.correlationTolerance} of real; ` +
      `pulse-sync excess within ${Math.round(c.syncRelativeTolerance * 100)}% of real; and every model closer to real ` +
      'than both still and oscillator (|log ratio|, |r - r_real|, |excess - excess_real|). * = not closer than both baselines',
  );
  out.push(`  ${pad('metric', 32)}${pad('real', 14)}${cols.map((s) => pad(name(s), 11)).join('')}pass`);
  for (const row of v.rows) {
    const real =
      row.kind === 'ratio'
        ? `1 (${row.realAbsolute !== undefined ? f3(row.realAbsolute) : '-'})`
        : `${sgn(row.real)}${f3(row.real)}`;
    const cells = cols.map((s) => {
      const x = row.values[s];
      if (x === undefined) return pad('', 11);
      const mark = s in row.beats && row.beats[s as 'lhmm'] === false ? '*' : '';
      return pad(`${row.kind === 'ratio' ? f2(x) : `${sgn(x)}${f3(x)}`}${mark}`, 11);
    });
    const missed = v.models.filter((m) => row.meets[m] === false).map((m) => name(m));
    const lost = (Object.keys(row.beats) as SystemName[]).filter((m) => row.beats[m as 'lhmm'] === false);
    const why = [
      missed.length ? `target: ${missed.join(', ')}` : '',
      lost.length ? `baselines: ${lost.map((m) => name(m)).join(', ')}` : '',
    ]
      .filter(Boolean)
      .join('; ');
    out.push(`  ${pad(row.metric, 32)}${pad(real, 14)}${cells.join('')}${row.pass ? 'yes' : `NO (${why})`}`);
  }
  out.push(`  ratio columns: real = 1 (real sd in deg, or 3-6 Hz power in deg^2)`);
  for (const m of v.perModel) {
    const n = v.rows.length;
    const met = v.rows.filter((r) => r.meets[m.model] === true).length;
    const beat = v.rows.filter((r) => r.beats[m.model] === true).length;
    out.push(
      `  ${pad(name(m.model), 9)} ${m.chosen ? `targets met ${met}/${n}, ` : ''}closer to real than both baselines ${beat}/${n}`,
    );
  }
  out.push(`  verdict: ${v.pass ? 'PASS' : 'FAIL'}`);
  return out;
}

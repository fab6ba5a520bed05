/** The console report of an evaluation: Table 1 in the paper's layout, dependency, beyond-the-paper metrics. */
import type { EvaluationResult, SystemName } from './evaluate.ts';
import { FEATURES } from './table1.ts';

const NAMES: Record<SystemName, string> = {
  lhmm: 'LHMM',
  tplhmm: 'TPLHMM',
  ctplhmm: 'CTPLHMM',
  still: 'still pose',
  oscillator: 'oscillator',
  otherEpisode: 'other ep.',
};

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
      out.push(`${pad(NAMES[sys], 12)}${cells}| ${ptxt}`);
    }
    const cmp = t.comparisons
      .filter((c) => c.a !== 'oscillator')
      .map(
        (c) =>
          `${NAMES[c.a]}-${NAMES[c.b]} ${c.feature} ${c.paired.meanDifference >= 0 ? '+' : ''}${f3(c.paired.meanDifference)} (paired p ${fp(c.paired.pValue)})`,
      );
    out.push(`  differences per episode: ${cmp.join('; ')}`);
  }
  const d = r.dependency.real.summary;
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
  for (const [m, s] of Object.entries(r.dependency.synthetic)) {
    if (!s) continue;
    out.push(
      `  synthesized by ${pad(NAMES[m as SystemName], 8)}: chi-square p < 0.001 ${s.dependentChi2}/${s.pairs}, perm p < 0.01 ` +
        `${s.dependentPerm01}/${s.permutationsTested}, segment-shuffle p < 0.01 ${s.dependentSegmentShuffle01}/${s.segmentShuffleTested}, NMI ${f3(s.nmiMin)}-${f3(s.nmiMax)} (median ${f3(s.nmiMedian)}, null ${f3(s.nullNmiMedian)})`,
    );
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
        `${pad(NAMES[sys], 12)}${pad(f2(s.lsdMean), 10)}${pad(f3(s.w1VelocityRelMean), 11)}${pad(f3(s.w1AccelerationRelMean), 11)}` +
          `${pad(f3(s.energyTorso.rmsToReal), 14)}${pad(f3(s.headTorsoRmsMean), 12)}| r ${f2(s.energyTorso.peakR)} at ${s.energyTorso.peakLagSeconds.toFixed(3)} s   ` +
          `r ${f2(s.headTorso[0].peakR)} at ${s.headTorso[0].peakLagSeconds.toFixed(3)} s`,
      );
    }
    out.push(
      `${pad('real', 12)}${pad('', 58)}| r ${f2(b.real.energyTorso.peakR)} at ${b.real.energyTorso.peakLagSeconds.toFixed(3)} s   ` +
        `r ${f2(b.real.headTorso[0].peakR)} at ${b.real.headTorso[0].peakLagSeconds.toFixed(3)} s`,
    );
  }
  const dg = r.diagnostics;
  out.push('');
  out.push('Diagnostics (per stream: ' + dg.streams.join(', ') + '):');
  out.push(`  real std (deg)                       ${dg.realStd.map(f2).join('  ')}`);
  out.push(
    `  real RMS of the modelled signal      ${dg.realShakeStd.map(f2).join('  ')}   (${dg.modelledSignal})`,
  );
  out.push(`  LHMM state-mean gap (median, deg)    ${dg.lhmmStateGap.map(f2).join('  ')}`);
  for (const [m, v] of Object.entries(dg.stateChangesPerSecond)) {
    if (v) out.push(`  ${pad(`${NAMES[m as SystemName]} state changes/s`, 37)}${v.map(f2).join('  ')}`);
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

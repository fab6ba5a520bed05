/**
 * Table 1 of the paper (section 4.1) from the per-seed, per-episode periodicity errors: each system's
 * feature cells, and every later model kind against every earlier one (then the oscillator against
 * the last) by paired and Welch t-tests on the per-episode errors averaged over seeds.
 */
import { STREAMS } from '../core/streams.ts';
import { modelKindIds } from '../models/kinds/index.ts';
import { BASELINES, type BaselineName } from './baselines.ts';
import type { EvaluationOptions, FeatureCell, SystemName, Table1Result } from './evaluation-result.ts';
import type { PtRule } from './periodicity-transform.ts';
import { pairedT, welchT } from './stats/welch-t.ts';
import { wilsonInterval } from './stats/wilson.ts';
import {
  type EpisodeErrors,
  FEATURES,
  type Feature,
  meanStd,
  medianIqr,
  type RealizationFeatures,
} from './table1.ts';

function cell(perSeed: EpisodeErrors[][], feature: Feature, goodError: number): FeatureCell {
  const seedStats = perSeed.map((eps) => meanStd(eps.map((e) => e[feature])));
  const means = seedStats.map((s) => s.mean);
  const ms = meanStd(means);
  const pooled = perSeed.flatMap((eps) => eps.flatMap((e) => e.realizationErrors[feature]));
  const q = medianIqr(pooled);
  const good = pooled.filter((v) => v < goodError).length;
  return {
    mean: ms.mean,
    std: meanStd(seedStats.map((s) => s.std)).mean,
    seedStd: ms.std,
    seedMin: Math.min(...means),
    seedMax: Math.max(...means),
    perSeed: seedStats,
    median: q.median,
    q1: q.q1,
    q3: q.q3,
    fractionGood: pooled.length ? good / pooled.length : Number.NaN,
    fractionGoodCi: wilsonInterval(good, pooled.length),
  };
}

function perEpisodeMean(perSeed: EpisodeErrors[][], feature: Feature): number[] {
  const nEp = perSeed[0]?.length ?? 0;
  return Array.from({ length: nEp }, (_, i) => meanStd(perSeed.map((s) => s[i][feature])).mean);
}

/**
 * Table 1 per PT rule and output mode (secondary output modes with the primary rule only). `errors`
 * maps `${rule}|${output}|${system}` to [seed][episode]; baselines are stored under the primary output.
 */
export function table1Results(
  opts: EvaluationOptions,
  systems: readonly SystemName[],
  errors: ReadonlyMap<string, EpisodeErrors[][]>,
  realFeat: ReadonlyMap<PtRule, RealizationFeatures[][]>,
): Table1Result[] {
  const table1: Table1Result[] = [];
  for (const rule of opts.motionOnly ? [] : opts.ptRules) {
    for (const output of opts.outputs) {
      if (rule !== opts.ptRules[0] && output !== opts.outputs[0]) continue;
      const res: Table1Result = { rule, output, systems: {}, comparisons: [], realMeans: {} };
      for (const system of systems) {
        const isBaseline = (BASELINES as readonly string[]).includes(system);
        const perSeed = errors.get(`${rule}|${isBaseline ? opts.outputs[0] : output}|${system}`);
        if (!perSeed) continue;
        const perStream: Record<string, number[]> = {};
        STREAMS.forEach((s, c) => {
          perStream[s] = [0, 1, 2].map(
            (k) => meanStd(perSeed.flatMap((eps) => eps.map((e) => e.perStream[c][k]))).mean,
          );
        });
        res.systems[system] = {
          frequency: cell(perSeed, 'frequency', opts.goodError),
          amplitude: cell(perSeed, 'amplitude', opts.goodError),
          energy: cell(perSeed, 'energy', opts.goodError),
          perStream,
        };
      }
      // Every later kind against every earlier one (registry order: the paper's LHMM, TPLHMM,
      // CTPLHMM), then the oscillator against the last kind.
      const kinds = modelKindIds();
      const pairs: [SystemName, SystemName][] = kinds.flatMap((a, j) =>
        kinds.slice(0, j).map((b): [SystemName, SystemName] => [a, b]),
      );
      pairs.push(['oscillator', kinds[kinds.length - 1]]);
      for (const [a, b] of pairs) {
        const ea = errors.get(
          `${rule}|${BASELINES.includes(a as BaselineName) ? opts.outputs[0] : output}|${a}`,
        );
        const eb = errors.get(`${rule}|${output}|${b}`);
        if (!ea || !eb) continue;
        for (const feature of FEATURES) {
          const xa = perEpisodeMean(ea, feature);
          const xb = perEpisodeMean(eb, feature);
          const ok = xa.map((v, i) => Number.isFinite(v) && Number.isFinite(xb[i]));
          const fa = xa.filter((_, i) => ok[i]);
          const fb = xb.filter((_, i) => ok[i]);
          if (fa.length < 3) continue;
          res.comparisons.push({ a, b, feature, paired: pairedT(fa, fb), welch: welchT(fa, fb) });
        }
      }
      const rf = realFeat.get(rule)!;
      STREAMS.forEach((s, c) => {
        const valid = rf.flatMap((ep) => ep.filter((r) => r.f[c] > 0));
        const m = (g: (r: RealizationFeatures) => number) => meanStd(valid.map(g)).mean;
        res.realMeans[s] = {
          frequency: m((r) => r.f[c]),
          amplitude: m((r) => r.a[c]),
          energy: m((r) => r.e[c]),
        };
      });
      table1.push(res);
    }
  }
  return table1;
}

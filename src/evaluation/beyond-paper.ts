/**
 * The motion figures beyond the paper (motion-metrics.ts) per output mode: each system's comparison
 * with the real motion, averaged over seeds, with the seed spread of its scalar figures.
 */
import { BASELINES } from './baselines.ts';
import type { EvaluationOptions, EvaluationResult, SystemName } from './evaluation-result.ts';
import {
  AXIS_NAMES,
  compareMotionStats,
  type MotionComparison,
  type MotionStats,
  realCorrelations,
} from './motion-metrics.ts';
import { meanStd } from './table1.ts';

/** `stats` maps `${output}|${system}` to the per-seed MotionStats (baselines under the primary output). */
export function beyondPaper(
  opts: EvaluationOptions,
  systems: readonly SystemName[],
  stats: ReadonlyMap<string, MotionStats[]>,
  realStats: MotionStats,
): EvaluationResult['beyond'] {
  const realCorr = realCorrelations(realStats);
  const beyond: EvaluationResult['beyond'] = [];
  for (const output of opts.outputs) {
    const entry: EvaluationResult['beyond'][number] = {
      output,
      systems: {},
      real: realCorr,
      axisNames: AXIS_NAMES,
    };
    for (const system of systems) {
      const isBaseline = (BASELINES as readonly string[]).includes(system);
      const seedStats = stats.get(`${isBaseline ? opts.outputs[0] : output}|${system}`);
      if (!seedStats) continue;
      const comps = seedStats.map((s) => compareMotionStats(realStats, s));
      const scalar = (c: MotionComparison): Record<string, number> => ({
        lsdMean: c.lsdMean,
        w1VelocityRelMean: c.w1VelocityRelMean,
        w1AccelerationRelMean: c.w1AccelerationRelMean,
        energyTorsoRms: c.energyTorso.rmsToReal,
        headTorsoRmsMean: c.headTorsoRmsMean,
      });
      const scalars = comps.map(scalar);
      const avg = averageComparisons(comps);
      const seedSpread: Record<string, number> = {};
      for (const k of Object.keys(scalars[0])) seedSpread[k] = meanStd(scalars.map((s) => s[k])).std;
      entry.systems[system] = { ...avg, seedSpread };
    }
    beyond.push(entry);
  }
  return beyond;
}

/** The mean of comparisons of several seeds (one is returned as is). */
function averageComparisons(list: MotionComparison[]): MotionComparison {
  if (list.length === 1) return list[0];
  const avgArr = (f: (c: MotionComparison) => number[]) =>
    f(list[0]).map((_, i) => list.reduce((a, c) => a + f(c)[i], 0) / list.length);
  const avg = (f: (c: MotionComparison) => number) => list.reduce((a, c) => a + f(c), 0) / list.length;
  const corr = (f: (c: MotionComparison) => MotionComparison['energyTorso']) => ({
    curve: avgArr((c) => f(c).curve),
    peakLagSeconds: avg((c) => f(c).peakLagSeconds),
    peakR: avg((c) => f(c).peakR),
    rmsToReal: avg((c) => f(c).rmsToReal),
  });
  return {
    lsd: avgArr((c) => c.lsd),
    lsdMean: avg((c) => c.lsdMean),
    w1Velocity: avgArr((c) => c.w1Velocity),
    w1VelocityRel: avgArr((c) => c.w1VelocityRel),
    w1VelocityRelMean: avg((c) => c.w1VelocityRelMean),
    w1Acceleration: avgArr((c) => c.w1Acceleration),
    w1AccelerationRel: avgArr((c) => c.w1AccelerationRel),
    w1AccelerationRelMean: avg((c) => c.w1AccelerationRelMean),
    energyTorso: corr((c) => c.energyTorso),
    headTorso: list[0].headTorso.map((_, k) => corr((c) => c.headTorso[k])),
    headTorsoRmsMean: avg((c) => c.headTorsoRmsMean),
  };
}

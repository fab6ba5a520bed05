/**
 * Which metrics tell the baselines from the models: for each, whether both MUST_LOSE baselines score
 * worse than every model (higher is worse for every metric judged).
 */
import { BASELINES, type BaselineName, MUST_LOSE } from './baselines.ts';
import type {
  EvaluationOptions,
  EvaluationResult,
  ModelName,
  OutputMode,
  SystemName,
  Table1Result,
} from './evaluation-result.ts';
import { FEATURES } from './table1.ts';

export function discrimination(
  opts: EvaluationOptions,
  table1: readonly Table1Result[],
  beyond: EvaluationResult['beyond'],
): EvaluationResult['discrimination'] {
  const discrimination: EvaluationResult['discrimination'] = [];
  const judge = (metric: string, output: OutputMode, value: (s: SystemName) => number | undefined) => {
    const models: Partial<Record<ModelName, number>> = {};
    const baselines: Partial<Record<BaselineName, number>> = {};
    for (const m of opts.models) {
      const v = value(m);
      if (v !== undefined) models[m] = v;
    }
    for (const b of BASELINES) {
      const v = value(b);
      if (v !== undefined) baselines[b] = v;
    }
    const worstModel = Math.max(...(Object.values(models) as number[]).filter(Number.isFinite));
    const beaten = MUST_LOSE.filter((b) => !((baselines[b] ?? Number.POSITIVE_INFINITY) > worstModel));
    discrimination.push({
      metric,
      output,
      models,
      baselines,
      separates: beaten.length === 0,
      note:
        beaten.length === 0
          ? 'both baselines score worse than every model'
          : `cannot tell ${beaten.join(' and ')} from the models (scores no worse than the worst model)`,
    });
  };
  for (const output of opts.outputs) {
    const t = table1.find((x) => x.rule === opts.ptRules[0] && x.output === output);
    if (t)
      for (const f of FEATURES)
        judge(`table1.${opts.ptRules[0]}.${f}`, output, (s) => t.systems[s]?.[f].mean);
    const b = beyond.find((x) => x.output === output)!;
    judge('lsdMean', output, (s) => b.systems[s]?.lsdMean);
    judge('w1VelocityRelMean', output, (s) => b.systems[s]?.w1VelocityRelMean);
    judge('w1AccelerationRelMean', output, (s) => b.systems[s]?.w1AccelerationRelMean);
    judge('energyTorsoRms', output, (s) => b.systems[s]?.energyTorso.rmsToReal);
    judge('headTorsoRmsMean', output, (s) => b.systems[s]?.headTorsoRmsMean);
  }
  return discrimination;
}

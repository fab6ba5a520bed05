/**
 * Laugh-motion figures of each system read against the real motion, and the done-when verdict:
 * for the chosen model(s), sd ratio and 3-6 Hz power ratio in [0.5, 2] for head and torso pitch,
 * the energy->torso and head->torso (pitch) peak correlations of the real sign and within 0.15 of
 * real, pulse-sync excess within 15% of real; and every model closer to the real motion than both
 * the still and the oscillator baselines on each of these (|log ratio| for ratios, |r - r_real| for
 * correlations, |excess - excess_real| for the sync).
 */
import { modelKindIds } from '../models/kinds/index.ts';
import { STREAMS } from '../core/streams.ts';
import type { BaselineName } from './baselines.ts';
import type { CorrelationPeak } from './cross-correlation.ts';
import type { ModelName, OutputMode, SystemName } from './evaluation-result.ts';
import { type POLARITIES, type PulseSyncResult, type SyncRates, scoredPolarity } from './laugh-metrics.ts';
import type { LaughMotion } from './motion-metrics.ts';

export interface LaughSystem {
  seeds: number;
  /** System / real per stream; geometric mean over seeds (ratios average in log). */
  sdRatio: number[];
  bandPowerRatio: number[];
  /** System / real power per stream in each of MOTION_BANDS (laugh-metrics.ts), geometric mean over seeds. */
  bandSplitRatio: number[][];
  /** Means over seeds. */
  energyTorso: CorrelationPeak;
  headTorso: CorrelationPeak[];
  /** Mean over seeds; the top-level rates are those of `polarity`, the one scored (from the real motion). */
  pulseSync: PulseSyncResult & SyncRates & { polarity: 'forward' | 'backward' };
  perSeed: LaughMotion[];
}

const amean = (v: readonly number[]) => v.reduce((a, b) => a + b, 0) / v.length;
const gmean = (v: readonly number[]) =>
  v.some((x) => !(x > 0)) ? (v.every((x) => x === 0) ? 0 : amean(v)) : Math.exp(amean(v.map(Math.log)));
const ratio = (a: number, b: number) => (b > 0 ? a / b : Number.NaN);

export function laughSystem(real: LaughMotion, perSeed: readonly LaughMotion[]): LaughSystem {
  const perStream = (f: (m: LaughMotion) => number[], r: number[]) =>
    r.map((rv, c) => gmean(perSeed.map((m) => ratio(f(m)[c], rv))));
  const peak = (f: (m: LaughMotion) => CorrelationPeak): CorrelationPeak => ({
    lagSeconds: amean(perSeed.map((m) => f(m).lagSeconds)),
    r: amean(perSeed.map((m) => f(m).r)),
  });
  const rates = (pol: (typeof POLARITIES)[number]): SyncRates => ({
    hitRate: amean(perSeed.map((m) => m.pulseSync[pol].hitRate)),
    chanceRate: amean(perSeed.map((m) => m.pulseSync[pol].chanceRate)),
    excess: amean(perSeed.map((m) => m.pulseSync[pol].excess)),
  });
  const polarity = scoredPolarity(real.pulseSync);
  const sync = { any: rates('any'), forward: rates('forward'), backward: rates('backward') };
  return {
    seeds: perSeed.length,
    sdRatio: perStream((m) => m.sd, real.sd),
    bandPowerRatio: perStream((m) => m.bandPower, real.bandPower),
    bandSplitRatio: real.bandSplit.map((bands, c) => perStream((m) => m.bandSplit[c], bands)),
    energyTorso: peak((m) => m.energyTorso),
    headTorso: real.headTorso.map((_, k) => peak((m) => m.headTorso[k])),
    pulseSync: {
      onsets: amean(perSeed.map((m) => m.pulseSync.onsets)),
      ...sync,
      ...sync[polarity],
      polarity,
    },
    perSeed: [...perSeed],
  };
}

export interface VerdictCriteria {
  /** Accepted range of the sd and band-power ratios. */
  ratioRange: [number, number];
  /** Max |r - r_real| of the peak correlations (and the sign must match). */
  correlationTolerance: number;
  /** Max |excess - excess_real| / |excess_real| of the pulse sync. */
  syncRelativeTolerance: number;
}

export const DEFAULT_CRITERIA: VerdictCriteria = {
  ratioRange: [0.5, 2],
  correlationTolerance: 0.15,
  syncRelativeTolerance: 0.15,
};

export type VerdictKind = 'ratio' | 'correlation' | 'sync';

export interface VerdictRow {
  metric: string;
  kind: VerdictKind;
  /** The real value: 1 for ratios, r for correlations, the excess for the sync. */
  real: number;
  /** For ratios, the real absolute value (sd in deg, power in deg^2) the ratios are relative to. */
  realAbsolute?: number;
  values: Partial<Record<SystemName, number>>;
  /** Distance to the real value: |ln ratio|, |r - r_real|, |excess - excess_real|. */
  distance: Partial<Record<SystemName, number>>;
  /** Chosen models: does the value meet the target? */
  meets: Partial<Record<ModelName, boolean>>;
  /** Every model: closer to real than both still and oscillator? */
  beats: Partial<Record<ModelName, boolean>>;
  /** Every chosen model meets the target and every model beats both baselines. */
  pass: boolean;
}

export interface LaughVerdict {
  output: OutputMode;
  models: ModelName[];
  criteria: VerdictCriteria;
  rows: VerdictRow[];
  perModel: { model: ModelName; chosen: boolean; meetsAll: boolean; beatsAll: boolean; failures: string[] }[];
  /** Every chosen model meets every target, and every model beats both baselines on every row. */
  pass: boolean;
}

const BEAT: readonly BaselineName[] = ['still', 'oscillator'];

export function distanceOf(kind: VerdictKind, value: number, real: number): number {
  if (!Number.isFinite(value)) return Number.POSITIVE_INFINITY;
  if (kind === 'ratio') return value > 0 ? Math.abs(Math.log(value)) : Number.POSITIVE_INFINITY;
  return Math.abs(value - real);
}

export function meetsTarget(kind: VerdictKind, value: number, real: number, c: VerdictCriteria): boolean {
  if (!Number.isFinite(value)) return false;
  if (kind === 'ratio') return value >= c.ratioRange[0] && value <= c.ratioRange[1];
  if (kind === 'correlation')
    return Math.sign(value) === Math.sign(real) && Math.abs(value - real) <= c.correlationTolerance;
  return Math.abs(value - real) <= c.syncRelativeTolerance * Math.abs(real);
}

/**
 * The verdict of one output mode. `models`: the chosen ones the targets apply to; every model in
 * `systems` must beat the baselines.
 */
export function laughVerdict(
  output: OutputMode,
  real: LaughMotion,
  systems: Partial<Record<SystemName, LaughSystem>>,
  models: readonly ModelName[],
  criteria: VerdictCriteria = DEFAULT_CRITERIA,
): LaughVerdict {
  const all = modelKindIds().filter((m) => systems[m]);
  const HP = STREAMS.indexOf('head_pitch');
  const TP = STREAMS.indexOf('torso_pitch');
  const defs: {
    metric: string;
    kind: VerdictKind;
    real: number;
    abs?: number;
    get: (s: LaughSystem) => number;
  }[] = [
    { metric: 'sd ratio head pitch', kind: 'ratio', real: 1, abs: real.sd[HP], get: (s) => s.sdRatio[HP] },
    { metric: 'sd ratio torso pitch', kind: 'ratio', real: 1, abs: real.sd[TP], get: (s) => s.sdRatio[TP] },
    {
      metric: '3-6 Hz power ratio head pitch',
      kind: 'ratio',
      real: 1,
      abs: real.bandPower[HP],
      get: (s) => s.bandPowerRatio[HP],
    },
    {
      metric: '3-6 Hz power ratio torso pitch',
      kind: 'ratio',
      real: 1,
      abs: real.bandPower[TP],
      get: (s) => s.bandPowerRatio[TP],
    },
    {
      metric: 'energy->torso pitch vel. peak r',
      kind: 'correlation',
      real: real.energyTorso.r,
      get: (s) => s.energyTorso.r,
    },
    {
      metric: 'head->torso pitch vel. peak r',
      kind: 'correlation',
      real: real.headTorso[0].r,
      get: (s) => s.headTorso[0].r,
    },
    {
      metric: `pulse sync excess (${scoredPolarity(real.pulseSync)})`,
      kind: 'sync',
      real: real.pulseSync[scoredPolarity(real.pulseSync)].excess,
      get: (s) => s.pulseSync.excess,
    },
  ];
  const rows: VerdictRow[] = defs.map((d) => {
    const values: VerdictRow['values'] = {};
    const distance: VerdictRow['distance'] = {};
    for (const [name, s] of Object.entries(systems) as [SystemName, LaughSystem][]) {
      values[name] = d.get(s);
      distance[name] = distanceOf(d.kind, d.get(s), d.real);
    }
    const meets: VerdictRow['meets'] = {};
    for (const m of models)
      if (systems[m]) meets[m] = meetsTarget(d.kind, d.get(systems[m]!), d.real, criteria);
    const beats: VerdictRow['beats'] = {};
    for (const m of all)
      beats[m] = BEAT.every((b) => (distance[m] ?? Number.POSITIVE_INFINITY) < (distance[b] ?? Number.NaN));
    const pass =
      models.every((m) => meets[m] === true) && all.length > 0 && all.every((m) => beats[m] === true);
    return {
      metric: d.metric,
      kind: d.kind,
      real: d.real,
      realAbsolute: d.abs,
      values,
      distance,
      meets,
      beats,
      pass,
    };
  });
  const perModel = all.map((model) => {
    const chosen = models.includes(model);
    const failures: string[] = [];
    for (const r of rows) {
      if (chosen && r.meets[model] !== true) failures.push(`${r.metric}: target`);
      if (r.beats[model] !== true) failures.push(`${r.metric}: not closer than both baselines`);
    }
    return {
      model,
      chosen,
      meetsAll: !chosen || rows.every((r) => r.meets[model] === true),
      beatsAll: rows.every((r) => r.beats[model] === true),
      failures,
    };
  });
  const present = models.filter((m) => systems[m]);
  return {
    output,
    models: [...models],
    criteria,
    rows,
    perModel,
    pass: present.length === models.length && rows.every((r) => r.pass),
  };
}

/**
 * Why the evaluation's numbers look as they do (EvaluationResult['diagnostics']): the real motion's
 * spread per stream, the LHMM state spacing and how often each model's synthesis changes state.
 */
import { FPS, N_STREAMS, STREAMS } from '../core/streams.ts';
import type { AudioFeatures, Episode } from '../core/types.ts';
import type { EvaluationOptions, EvaluationResult, ModelAccess, ModelName } from './evaluation-result.ts';
import { medianIqr, type RealizationSet } from './table1.ts';

export function computeDiagnostics(
  episodes: readonly Episode[],
  features: readonly AudioFeatures[],
  sets: readonly RealizationSet[],
  access: ModelAccess,
  opts: EvaluationOptions,
): EvaluationResult['diagnostics'] {
  const realStd: number[] = [];
  const realShakeStd: number[] = [];
  for (let c = 0; c < N_STREAMS; c++) {
    let n = 0;
    let s = 0;
    let s2 = 0;
    let m2 = 0;
    for (const ep of episodes) {
      const x = ep.motion.streams[c];
      const y = access.modelledSignal ? access.modelledSignal(x) : x;
      for (let t = 0; t < x.length; t++) {
        s += x[t];
        s2 += x[t] * x[t];
        m2 += y[t] * y[t];
        n++;
      }
    }
    realStd.push(n > 1 ? Math.sqrt(Math.max(0, s2 / n - (s / n) ** 2)) : Number.NaN);
    realShakeStd.push(n > 0 ? Math.sqrt(m2 / n) : Number.NaN);
  }
  const keys = [...new Set(sets.flatMap((st) => st.list.map((r) => r.key)))];
  const lhmmStateGap = Array.from({ length: N_STREAMS }, (_, c) => {
    const gaps: number[] = [];
    for (const k of keys) {
      const m = access.lhmm(k, c);
      if (!m) continue;
      const u = [...new Set(m.means)].sort((a, b) => a - b);
      const g = u.slice(1).map((v, i) => v - u[i]);
      if (g.length) gaps.push(medianIqr(g).median);
    }
    return medianIqr(gaps).median;
  });
  const stateChangesPerSecond: Partial<Record<ModelName, number[]>> = {};
  if (access.synthesizeStates) {
    for (const model of opts.models) {
      const ch = new Array<number>(N_STREAMS).fill(0);
      let frames = 0;
      for (const [i, ep] of episodes.entries()) {
        const st = access.synthesizeStates(ep, features[i], model, opts.seeds[0]);
        for (let c = 0; c < N_STREAMS; c++)
          for (let t = 1; t < st[c].length; t++) if (st[c][t] !== st[c][t - 1]) ch[c]++;
        frames += st[0].length;
      }
      const fps = episodes[0]?.motion.fps ?? FPS;
      stateChangesPerSecond[model] = ch.map((v) => (frames ? v / (frames / fps) : Number.NaN));
    }
  }
  return {
    streams: [...STREAMS],
    realStd,
    realShakeStd,
    modelledSignal: access.modelledSignal ? 'the bundle posture split (shake)' : 'the raw angles',
    lhmmStateGap,
    stateChangesPerSecond,
  };
}

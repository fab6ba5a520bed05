/**
 * Where the motion's bands go between the real motion and a bundle's synthesis (models/README.md, "Where
 * the pulse band is lost"). Per stream, the band powers (MOTION_BANDS) of
 * - the real shake: the stream minus the bundle's posture split, what the shake chains model;
 * - its Viterbi reconstruction by the bundle's LHMM chains: the state means of the most likely path over
 *   the whole episode, the generator switching at the delayed phone boundaries as in synthesis. The best
 *   these emissions can draw;
 * - that reconstruction through the smooth output's curve (smooth-curve.ts);
 * - a synthesis's sampled state means (the shake alone), and their smooth curve;
 * each pooled over the episodes and given relative to the real shake's.
 */
import type { GeneratorKey } from '../core/phonemes.ts';
import type { AudioFeatures, Episode } from '../core/types.ts';
import { type Bundle, bundlePostureSplit, resolveGenerator } from '../models/bundle.ts';
import { compileTopology, flattenRows, viterbi } from '../models/forward-backward.ts';
import { logNormalPdf } from '../models/gaussian.ts';
import type { LhmmParams } from '../models/model-types.ts';
import { splitPosture } from '../models/posture.ts';
import { smoothStateMeans } from '../synthesis/smooth-curve.ts';
import { delaySegments, planSegments, synthesizeDetailed } from '../synthesis/synthesize.ts';
import { bandPower, MOTION_BANDS } from './laugh-metrics.ts';
import { WelchAccumulator } from './spectral.ts';

export const PULSE_LOSS_ROWS = ['real', 'viterbi', 'viterbiSmooth', 'sampled', 'sampledSmooth'] as const;
export type PulseLossRow = (typeof PULSE_LOSS_ROWS)[number];

export interface StreamPulseLosses {
  stream: number;
  /** The real shake's power per band (deg^2, Welch segments pooled over the episodes). */
  realPower: number[];
  /** Per row, power per band over the real shake's (the real row is 1). */
  ratio: Record<PulseLossRow, number[]>;
  /** State changes per second: of the Viterbi path and of the sampled path. */
  changesPerSecond: { viterbi: number; sampled: number };
  /** Residual sum of squares of the Viterbi reconstruction over the real shake's. */
  viterbiResidual: number;
}

/** The generator key of every frame: the phones' segments read `lag` frames late, as synthesis does. */
export function frameGenerators(bundle: Bundle, episode: Episode, T: number): GeneratorKey[] {
  const fps = bundle.fps;
  const plan = delaySegments(planSegments(episode.phones, fps), bundle.features.phoneLagFrames ?? 0, T);
  const keys = new Array<GeneratorKey>(T).fill('sil');
  for (const s of plan) for (let t = s.a; t < Math.min(s.b, T); t++) keys[t] = s.key as GeneratorKey;
  return keys;
}

/**
 * The most likely state path of `signal` under one stream's LHMM chains with the generator of each frame
 * (carried bundles: the generators share the chain's states; each has its own rows and Gaussians), and
 * its state means.
 */
export function switchingViterbi(
  bundle: Bundle,
  stream: number,
  signal: ArrayLike<number>,
  generators: readonly GeneratorKey[],
): { path: Int32Array; means: Float64Array } {
  const T = signal.length;
  const chains = new Map<GeneratorKey, LhmmParams>();
  const chainOf = (k: GeneratorKey): LhmmParams => {
    let ch = chains.get(k);
    if (!ch) {
      const lhmm = resolveGenerator(bundle, k).entry.lhmm;
      if (!lhmm) throw new Error(`pulse losses: generator ${k} has no LHMM`);
      ch = lhmm.chains[stream];
      chains.set(k, ch);
    }
    return ch;
  };
  const first = chainOf(generators[0] ?? 'sil');
  const N = first.nStates;
  const topo = compileTopology(first.succ);
  const logEmis = new Float64Array(T * N);
  const trans = new Float64Array(T * topo.nnz);
  const rows = new Map<LhmmParams, Float64Array>();
  for (let t = 0; t < T; t++) {
    const ch = chainOf(generators[t]);
    if (ch.nStates !== N)
      throw new Error('pulse losses: the generators do not share one chain (a restart bundle)');
    for (let j = 0; j < N; j++) logEmis[t * N + j] = logNormalPdf(signal[t], ch.means[j], ch.sds[j]);
    let r = rows.get(ch);
    if (!r) {
      r = flattenRows(topo, ch.A);
      rows.set(ch, r);
    }
    trans.set(r, t * topo.nnz);
  }
  const { path } = viterbi(topo, first.pi, logEmis, T, trans, topo.nnz);
  const means = Float64Array.from(path, (s, t) => chainOf(generators[t]).means[s]);
  return { path, means };
}

const changes = (p: Int32Array): number => {
  let n = 0;
  for (let t = 1; t < p.length; t++) if (p[t] !== p[t - 1]) n++;
  return n;
};

/** The pulse-loss figures of a carried bundle on some episodes (features: each episode's audio features). */
export function pulseLosses(
  bundle: Bundle,
  episodes: readonly Episode[],
  features: readonly AudioFeatures[],
  streams: readonly number[],
  opts: { model?: string; seed?: number } = {},
): StreamPulseLosses[] {
  if (bundle.chainState !== 'carried')
    throw new Error('pulse losses: the Viterbi reconstruction needs a carried bundle (one chain per stream)');
  const fps = bundle.fps;
  const synth = episodes.map((ep, i) =>
    synthesizeDetailed(
      bundle,
      { phones: ep.phones, features: features[i] },
      { model: opts.model ?? 'ctplhmm', seed: opts.seed ?? 1, output: 'means' },
    ),
  );
  return streams.map((c) => {
    // Welch segments pooled over the episodes, as the evaluation's band powers are (MotionStats).
    const psd = Object.fromEntries(
      PULSE_LOSS_ROWS.map((r) => [r, new WelchAccumulator({ fs: fps, nperseg: 256 })]),
    ) as Record<PulseLossRow, WelchAccumulator>;
    let frames = 0;
    let vChanges = 0;
    let sChanges = 0;
    let resid = 0;
    let realSS = 0;
    for (const [i, ep] of episodes.entries()) {
      const shake = splitPosture(ep.motion.streams[c], bundlePostureSplit(bundle)).shake;
      const T = Math.min(shake.length, synth[i].means[c].length);
      if (T < 2) continue;
      const real = shake.subarray(0, T);
      const { path, means } = switchingViterbi(bundle, c, real, frameGenerators(bundle, ep, T));
      const sampled = synth[i].means[c].slice(0, T);
      const signals: [PulseLossRow, Float64Array][] = [
        ['real', real],
        ['viterbi', means],
        ['viterbiSmooth', smoothStateMeans(means)],
        ['sampled', sampled],
        ['sampledSmooth', smoothStateMeans(sampled)],
      ];
      for (const [row, x] of signals) psd[row].add(x);
      for (let t = 0; t < T; t++) {
        resid += (means[t] - real[t]) ** 2;
        realSS += real[t] ** 2;
      }
      vChanges += changes(path);
      sChanges += changes(synth[i].states[c].subarray(0, T));
      frames += T;
    }
    const power = (r: PulseLossRow) => {
      const p = psd[r].result();
      return MOTION_BANDS.map(([lo, hi]) => bandPower(p, lo, hi));
    };
    const realPower = power('real');
    const ratio = Object.fromEntries(
      PULSE_LOSS_ROWS.map((r) => [r, power(r).map((v, b) => v / realPower[b])]),
    ) as Record<PulseLossRow, number[]>;
    return {
      stream: c,
      realPower,
      ratio,
      changesPerSecond: {
        viterbi: (vChanges / (frames || 1)) * fps,
        sampled: (sChanges / (frames || 1)) * fps,
      },
      viterbiResidual: resid / (realSS || 1),
    };
  });
}

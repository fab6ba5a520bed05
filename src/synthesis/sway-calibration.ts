/**
 * Variance calibration of a carried bundle's sway chains: the global-variance compensation of HMM-based
 * speech synthesis (Toda & Tokuda 2007). A chain's sampled, smoothed state means have less variance than
 * the signal it was fitted to. On the simulated training subjects the sway curve of head pitch has two
 * thirds of the recorded posture band's variance on each of them (1.2 against 1.7 deg^2 on s1, 1.3
 * against 2.0 on s2), so lean and tilt look timid.
 *
 * Per stream and sway kind, the gain g makes the synthesized posture band (the sway chains' smooth
 * curve) over the training frames as large as the recorded one (the bundle's posture / shake split),
 * each minus its episode mean: g^2 = sum real / sum synthesized. g scales the sway chains' emissions
 * (means and sds), which are deviations from the rest pose; the curve is linear in them, so one step is
 * exact and the synthesis code is unchanged. The shake chains are left as trained (models/README.md,
 * "Sway calibration", for what scaling them does to a held-out subject).
 */
import { centredSumOfSquares } from '../core/moments.ts';
import { hashString } from '../core/prng.ts';
import { N_STREAMS } from '../core/streams.ts';
import type { AudioFeatures, Episode } from '../core/types.ts';
import { type Bundle, bundlePostureSplit } from '../models/bundle.ts';
import { splitPosture } from '../models/posture.ts';
import { synthesizeDetailed } from './synthesize.ts';

/** The sway chain kinds of a bundle entry; each is calibrated on the output of the model kind of its name. */
export const SWAY_KINDS = ['lhmm', 'tplhmm'] as const;
export type SwayKind = (typeof SWAY_KINDS)[number];

export interface SwayCalibration {
  method: 'posture-band variance of the training frames';
  subjects: string[];
  /** Per sway kind, one gain per stream (1 where a variance is 0). */
  gains: Record<SwayKind, number[]>;
}

export interface PostureBandVariance {
  frames: number;
  real: number[];
  synth: number[];
}

/**
 * Per model kind, subject and stream: the within-episode variance of the posture band, real (the
 * bundle's split) and synthesized (the sway's smooth curve), frames pooled. The real one is split once
 * per episode for all kinds: every kind synthesizes the same frames from the same phones.
 */
export function postureBandVariances(
  bundle: Bundle,
  episodes: readonly Episode[],
  features: readonly AudioFeatures[],
  models: readonly string[],
  seed: number,
): Map<string, Map<string, PostureBandVariance>> {
  const split = bundlePostureSplit(bundle);
  const out = new Map(models.map((model) => [model, new Map<string, PostureBandVariance>()]));
  for (const [i, ep] of episodes.entries()) {
    let real: number[] | null = null;
    for (const model of models) {
      const m = synthesizeDetailed(
        bundle,
        { phones: ep.phones, features: features[i] },
        { model, seed: hashString(`${seed}:sway-calibration:${ep.subject}/${ep.id}`) },
      );
      const T = Math.min(ep.motion.streams[0].length, m.streams[0].length);
      if (T < 2) continue;
      real ??= ep.motion.streams.map((y) =>
        centredSumOfSquares(splitPosture(y.subarray(0, T), split).posture),
      );
      const sums = out.get(model)!;
      let s = sums.get(ep.subject);
      if (!s)
        sums.set(
          ep.subject,
          (s = { frames: 0, real: Array(N_STREAMS).fill(0), synth: Array(N_STREAMS).fill(0) }),
        );
      for (let c = 0; c < N_STREAMS; c++) {
        s.real[c] += real[c];
        s.synth[c] += centredSumOfSquares(m.posture[c].subarray(0, T));
      }
      s.frames += T;
    }
  }
  for (const sums of out.values())
    for (const s of sums.values())
      for (let c = 0; c < N_STREAMS; c++) {
        s.real[c] /= s.frames;
        s.synth[c] /= s.frames;
      }
  return out;
}

/** g_c = sqrt(sum over frames of real / of synthesized); 1 where either is 0 or not finite. */
export function pooledGains(perSubject: Map<string, PostureBandVariance>): number[] {
  return Array.from({ length: N_STREAMS }, (_, c) => {
    let real = 0;
    let synth = 0;
    for (const s of perSubject.values()) {
      real += s.real[c] * s.frames;
      synth += s.synth[c] * s.frames;
    }
    const g = Math.sqrt(real / synth);
    return Number.isFinite(g) && g > 0 ? g : 1;
  });
}

/** The gains of a carried bundle with sway chains, from its training episodes (null otherwise). */
export function swayCalibration(
  bundle: Bundle,
  episodes: readonly Episode[],
  features: readonly AudioFeatures[],
  seed: number,
): SwayCalibration | null {
  if (bundle.chainState !== 'carried' || !Object.values(bundle.generators).some((g) => g.sway)) return null;
  const variances = postureBandVariances(bundle, episodes, features, SWAY_KINDS, seed);
  const gains = Object.fromEntries(SWAY_KINDS.map((k) => [k, pooledGains(variances.get(k)!)])) as Record<
    SwayKind,
    number[]
  >;
  return {
    method: 'posture-band variance of the training frames',
    subjects: [...new Set(episodes.map((e) => e.subject))],
    gains,
  };
}

/**
 * A copy of the bundle whose sway chains emit `gains[kind][stream]` times their means and sds; entries
 * that shared a chains array share the scaled one. Nothing of the input is changed, and the copy's
 * chains are new objects, so no sampler compiled from the old ones is reused.
 */
export function scaledSway(bundle: Bundle, gains: Record<SwayKind, number[]>): Bundle {
  type Chains = { means: number[]; sds: number[] }[];
  const replaced = new Map<object, Chains>();
  const scale = <C extends Chains>(chains: C, g: number[]): C => {
    let next = replaced.get(chains);
    if (!next) {
      next = chains.map((ch, c) => ({
        ...ch,
        means: ch.means.map((v) => v * g[c]),
        sds: ch.sds.map((v) => v * g[c]),
      }));
      replaced.set(chains, next);
    }
    return next as C;
  };
  const generators = Object.fromEntries(
    Object.entries(bundle.generators).map(([key, e]) => [
      key,
      e.sway
        ? {
            ...e,
            sway: {
              lhmm: { ...e.sway.lhmm, chains: scale(e.sway.lhmm.chains, gains.lhmm) },
              tplhmm: { ...e.sway.tplhmm, chains: scale(e.sway.tplhmm.chains, gains.tplhmm) },
            },
          }
        : e,
    ]),
  );
  return { ...bundle, generators };
}

/** The bundle with its sway chains calibrated and the calibration in its provenance (a copy). */
export function withSwayCalibration(bundle: Bundle, cal: SwayCalibration): Bundle {
  return { ...scaledSway(bundle, cal.gains), provenance: { ...bundle.provenance, swayCalibration: cal } };
}

/**
 * Table 1 of the paper (section 4.1): per phone realization and stream, the main frequency,
 * amplitude and energy of the Periodicity Transform's main component; averaged over an episode's
 * realizations; normalized error |x_s - x_h| / x_h per feature; mean (std) over test episodes.
 *
 * Short realizations. A laughter phone lasts ~0.1-0.3 s (13-38 frames), fewer than two periods of
 * the 1.3-5 Hz shaking the table measures (25-100 frames). The default policy 'context' analyses
 * such a realization in a window of at least `minSeconds` (default 1 s) centred on it and clamped
 * to the episode, the same window in the real and the synthetic motion; the period search then
 * reaches fps/(N/2) (2 Hz for a 1 s window; longer phones reach 0.8 Hz). Policy 'skip' drops them
 * instead. Either way the counts of extended and skipped realizations are reported.
 * Consecutive realizations of the same generator are merged first, as the paper's corpus does
 * (section 2: "the sum of phoneme lasting time is viewed as one phoneme duration").
 */
import { generatorKey, type GeneratorKey } from '../core/phonemes.ts';
import { N_STREAMS } from '../core/streams.ts';
import type { Motion, PhoneSegment } from '../core/types.ts';
import { mainComponent, type PtRule } from './periodicity-transform.ts';

export type ShortPolicy = 'context' | 'skip';

export interface WindowOptions {
  policy: ShortPolicy;
  /** Minimum analysed length (s). */
  minSeconds: number;
}

export const DEFAULT_WINDOW: WindowOptions = { policy: 'context', minSeconds: 1 };

export interface Realization {
  key: GeneratorKey;
  /** The realization's own frames [start, end). */
  start: number;
  end: number;
  /** The analysed window [winStart, winEnd). */
  winStart: number;
  winEnd: number;
  extended: boolean;
}

export interface RealizationSet {
  list: Realization[];
  /** Merged realizations in the episode (before skipping). */
  total: number;
  extended: number;
  skipped: number;
}

/** Frame ranges of the (merged) phone realizations of an episode and their analysis windows. */
export function realizations(
  phones: readonly PhoneSegment[],
  nFrames: number,
  fps: number,
  opts: WindowOptions = DEFAULT_WINDOW,
): RealizationSet {
  const merged: { key: GeneratorKey; start: number; end: number }[] = [];
  for (const ph of phones) {
    const key = generatorKey(ph.label, ph.intensity);
    const start = Math.max(0, Math.round(ph.start * fps));
    const end = Math.min(nFrames, Math.round(ph.end * fps));
    if (end <= start) continue;
    const last = merged[merged.length - 1];
    if (last && last.key === key && last.end >= start) last.end = Math.max(last.end, end);
    else merged.push({ key, start, end });
  }
  const minLen = Math.round(opts.minSeconds * fps);
  const list: Realization[] = [];
  let extended = 0;
  let skipped = 0;
  for (const m of merged) {
    const len = m.end - m.start;
    if (len >= minLen) {
      list.push({ ...m, winStart: m.start, winEnd: m.end, extended: false });
      continue;
    }
    if (opts.policy === 'skip' || nFrames < minLen) {
      skipped++;
      continue;
    }
    const centre = (m.start + m.end) / 2;
    let ws = Math.round(centre - minLen / 2);
    ws = Math.max(0, Math.min(nFrames - minLen, ws));
    list.push({ ...m, winStart: ws, winEnd: ws + minLen, extended: true });
    extended++;
  }
  return { list, total: merged.length, extended, skipped };
}

/** Features of one realization: [stream] -> frequency (Hz), amplitude (deg), energy (deg^2); NaN = no period. */
export interface RealizationFeatures {
  f: Float64Array;
  a: Float64Array;
  e: Float64Array;
}

export interface PtSettings {
  rule: PtRule;
  fMin: number;
  fMax: number;
  linearDetrend: boolean;
}

export const DEFAULT_PT: PtSettings = { rule: 'fractional', fMin: 0.8, fMax: 12, linearDetrend: true };

/** PT features of every realization window of a motion. A flat window gives f = a = e = 0. */
export function analyseMotion(
  motion: Motion,
  set: RealizationSet,
  pt: PtSettings = DEFAULT_PT,
): RealizationFeatures[] {
  return set.list.map((r) => {
    const f = new Float64Array(N_STREAMS);
    const a = new Float64Array(N_STREAMS);
    const e = new Float64Array(N_STREAMS);
    for (let c = 0; c < N_STREAMS; c++) {
      const seg = motion.streams[c].subarray(r.winStart, r.winEnd);
      const m = mainComponent(seg, {
        fps: motion.fps,
        fMin: pt.fMin,
        fMax: pt.fMax,
        linearDetrend: pt.linearDetrend,
        rule: pt.rule,
      });
      f[c] = m.frequency;
      a[c] = m.amplitude;
      e[c] = m.energy;
    }
    return { f, a, e };
  });
}

export const FEATURES = ['frequency', 'amplitude', 'energy'] as const;
export type Feature = (typeof FEATURES)[number];

export interface EpisodeErrors {
  /** Error per feature, averaged over the streams that have a real period. */
  frequency: number;
  amplitude: number;
  energy: number;
  /** Per stream: [frequency, amplitude, energy] errors (NaN where the real stream has no period). */
  perStream: number[][];
  /** Per-realization, per-stream errors (for medians and the fraction under 20%). */
  realizationErrors: { frequency: number[]; amplitude: number[]; energy: number[] };
}

/**
 * Episode-level errors: per stream, mean over the realizations whose real window has a period
 * (a synthetic window without one counts as 0, i.e. error 1), then |x_s - x_h|/x_h, then the mean
 * over streams.
 */
export function episodeErrors(real: RealizationFeatures[], synth: RealizationFeatures[]): EpisodeErrors {
  const perStream: number[][] = [];
  const rz = { frequency: [] as number[], amplitude: [] as number[], energy: [] as number[] };
  const sums = [0, 0, 0];
  const counts = [0, 0, 0];
  for (let c = 0; c < N_STREAMS; c++) {
    const h = [0, 0, 0];
    const s = [0, 0, 0];
    let n = 0;
    for (let r = 0; r < real.length; r++) {
      if (!(real[r].f[c] > 0)) continue;
      const hv = [real[r].f[c], real[r].a[c], real[r].e[c]];
      const sv = [synth[r].f[c], synth[r].a[c], synth[r].e[c]];
      for (let k = 0; k < 3; k++) {
        h[k] += hv[k];
        s[k] += sv[k];
      }
      rz.frequency.push(Math.abs(sv[0] - hv[0]) / hv[0]);
      rz.amplitude.push(Math.abs(sv[1] - hv[1]) / hv[1]);
      rz.energy.push(Math.abs(sv[2] - hv[2]) / hv[2]);
      n++;
    }
    const errs = [0, 1, 2].map((k) => (n > 0 && h[k] > 0 ? Math.abs(s[k] - h[k]) / h[k] : Number.NaN));
    perStream.push(errs);
    for (let k = 0; k < 3; k++) {
      if (Number.isFinite(errs[k])) {
        sums[k] += errs[k];
        counts[k]++;
      }
    }
  }
  const avg = (k: number) => (counts[k] > 0 ? sums[k] / counts[k] : Number.NaN);
  return { frequency: avg(0), amplitude: avg(1), energy: avg(2), perStream, realizationErrors: rz };
}

/** Mean of the per-stream feature values over realizations with a real period (for baselines). */
export function subjectMeans(features: RealizationFeatures[][]): { f: number[]; a: number[] } {
  const f = new Array<number>(N_STREAMS).fill(0);
  const a = new Array<number>(N_STREAMS).fill(0);
  const n = new Array<number>(N_STREAMS).fill(0);
  for (const ep of features) {
    for (const r of ep) {
      for (let c = 0; c < N_STREAMS; c++) {
        if (!(r.f[c] > 0)) continue;
        f[c] += r.f[c];
        a[c] += r.a[c];
        n[c]++;
      }
    }
  }
  return { f: f.map((v, c) => (n[c] ? v / n[c] : 0)), a: a.map((v, c) => (n[c] ? v / n[c] : 0)) };
}

export interface MeanStd {
  mean: number;
  std: number;
  n: number;
}

/** Mean and sample std of the finite values. */
export function meanStd(values: readonly number[]): MeanStd {
  const v = values.filter(Number.isFinite);
  const n = v.length;
  if (n === 0) return { mean: Number.NaN, std: Number.NaN, n: 0 };
  const mean = v.reduce((a, b) => a + b, 0) / n;
  const std = n > 1 ? Math.sqrt(v.reduce((a, b) => a + (b - mean) ** 2, 0) / (n - 1)) : 0;
  return { mean, std, n };
}

/** Median and inter-quartile range (linear interpolation, as numpy's default). */
export function medianIqr(values: readonly number[]): { median: number; q1: number; q3: number } {
  const v = values.filter(Number.isFinite).sort((a, b) => a - b);
  const q = (p: number) => {
    if (v.length === 0) return Number.NaN;
    const i = p * (v.length - 1);
    const lo = Math.floor(i);
    const hi = Math.min(v.length - 1, lo + 1);
    return v[lo] + (v[hi] - v[lo]) * (i - lo);
  };
  return { median: q(0.5), q1: q(0.25), q3: q(0.75) };
}

/** The paper's Table 1 (mean (std) over its 54 test sequences). */
export const PAPER_TABLE1 = {
  lhmm: { frequency: [0.21, 0.074], amplitude: [0.24, 0.1], energy: [0.41, 0.071] },
  tplhmm: { frequency: [0.17, 0.063], amplitude: [0.19, 0.066], energy: [0.34, 0.057] },
  ctplhmm: { frequency: [0.17, 0.061], amplitude: [0.2, 0.059], energy: [0.31, 0.052] },
} as const;

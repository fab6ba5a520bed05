/**
 * Does the synthesized body laugh? Metrics that see the shake, the audio lock and the head-torso
 * coupling, pooled over the test episodes of one system and read against the real motion:
 * - sd ratio per stream: pooled within-episode standard deviation (each episode's own mean removed),
 *   so a constant offset between episodes is not counted as motion;
 * - band power in 3-6 Hz per stream: the Welch PSD (MotionStats' accumulators) integrated over the
 *   laugh-pulse band (the shake rides on the ~4-6 Hz pulses, ../shared/laughter-facts.md);
 * - peak lagged correlation within +-0.3 s (one pulse period either side) of audio energy vs torso
 *   pitch velocity and of head vs torso velocity per axis, taken from MotionStats' +-0.5 s curves;
 * - laugh-pulse sync (after BeatAlign in gesture generation): see PulseSync.
 */
import { centredMovingAverage } from '../analysis/moving-average.ts';
import type { Rng } from '../core/prng.ts';
import type { PhoneSegment } from '../core/types.ts';
import { type CorrelationPeak, peakOf } from './cross-correlation.ts';
import type { Psd } from './spectral.ts';

/** The laugh-pulse band (Hz). */
export const PULSE_BAND: readonly [number, number] = [3, 6];
/**
 * The bands of the motion's power split (Hz): posture and lean, the slower body movement (Mancini et al.
 * 2012: 1.27-3.66 Hz), the laugh pulse, and what lies above it (steps, jitter). Where a model puts the
 * power it misses in the pulse band shows which part of the motion it makes instead.
 */
export const MOTION_BANDS: readonly (readonly [number, number])[] = [
  [0.2, 1.3],
  [1.3, 3],
  PULSE_BAND,
  [6, 12],
];
/** Lag range (s) of the reported correlation peaks: about one pulse period either side. */
export const PEAK_LAG_SECONDS = 0.3;
/** Vowel phones; a vowel onset (the start of one of these phones) marks a laugh pulse. */
export const VOWELS: ReadonlySet<string> = new Set(['a', 'e', 'ic', 'o']);

/** Integral of a PSD over [lo, hi] Hz (bins whose centre lies in the band, times the bin width). */
export function bandPower(psd: Psd, lo: number, hi: number): number {
  if (psd.freqs.length < 2) return 0;
  const df = psd.freqs[1] - psd.freqs[0];
  let s = 0;
  for (let k = 0; k < psd.freqs.length; k++) if (psd.freqs[k] >= lo && psd.freqs[k] <= hi) s += psd.power[k];
  return s * df;
}

/** Standard deviation pooled over episodes, each around its own mean: sqrt(sum SS / sum (n_i - 1)). */
export class PooledSd {
  private ss = 0;
  private dof = 0;

  add(x: ArrayLike<number>): void {
    const n = x.length;
    if (n < 2) return;
    // Around the first sample first: a constant episode then sums to exactly 0.
    const x0 = x[0];
    let m = 0;
    for (let i = 0; i < n; i++) m += x[i] - x0;
    m /= n;
    for (let i = 0; i < n; i++) this.ss += (x[i] - x0 - m) * (x[i] - x0 - m);
    this.dof += n - 1;
  }

  result(): number {
    return this.dof > 0 ? Math.sqrt(this.ss / this.dof) : Number.NaN;
  }
}

/** Peak (largest |r|) of a lagged-correlation curve over lags -maxLag..maxLag, restricted to +-limit s. */
export function peakWithin(
  curve: Float64Array,
  maxLag: number,
  fps: number,
  limitSeconds: number,
): CorrelationPeak {
  const l = Math.min(maxLag, Math.round(limitSeconds * fps));
  return peakOf(curve.subarray(maxLag - l, maxLag + l + 1), l, fps);
}

/** Start times (s) of the vowel phones. */
export function vowelOnsets(phones: readonly PhoneSegment[]): number[] {
  return phones.filter((p) => VOWELS.has(p.label)).map((p) => p.start);
}

export interface PulseSyncOptions {
  /** Half-width (s) of the window around an onset in which an extremum counts (default 0.06). */
  windowSeconds?: number;
  /** An extremum must exceed this many episode velocity sds in |velocity| (default 0.5). */
  threshold?: number;
  /** Circular shifts of the onset list per episode for the chance rate (default 20). */
  shifts?: number;
  /** Length (s) of the centred moving average applied to the velocity first (default 0.072). */
  smoothSeconds?: number;
}

/** Which velocity extrema count: of either sign (|v| maxima), forward (+pitch, v maxima) or backward. */
export type Polarity = 'any' | 'forward' | 'backward';
export const POLARITIES: readonly Polarity[] = ['any', 'forward', 'backward'];

export interface SyncRates {
  /** Share of vowel onsets with a velocity extremum within +-window. */
  hitRate: number;
  /** The same share with the onset lists circularly shifted by random offsets (mean over shifts). */
  chanceRate: number;
  /** hitRate - chanceRate: how much more often than chance the motion peaks at the pulses. */
  excess: number;
}

export type PulseSyncResult = { onsets: number } & Record<Polarity, SyncRates>;

/**
 * Times (s) of the velocity extrema of a polarity: local maxima (>= the previous frame, > the next)
 * of |v| ('any'), v ('forward') or -v ('backward') above threshold x the episode's velocity sd.
 * v[i] is a forward difference, at time (i + 0.5) / fps.
 */
export function velocityExtrema(
  v: ArrayLike<number>,
  fps: number,
  threshold = 0.5,
  polarity: Polarity = 'any',
): number[] {
  const n = v.length;
  let m = 0;
  for (let i = 0; i < n; i++) m += v[i];
  m /= n || 1;
  let s = 0;
  for (let i = 0; i < n; i++) s += (v[i] - m) * (v[i] - m);
  const sd = n > 1 ? Math.sqrt(s / n) : 0;
  const min = threshold * sd;
  const f = polarity === 'any' ? Math.abs : polarity === 'forward' ? (x: number) => x : (x: number) => -x;
  const out: number[] = [];
  for (let i = 1; i + 1 < n; i++) {
    const a = f(v[i]);
    if (a > min && a > 0 && a >= f(v[i - 1]) && a > f(v[i + 1])) out.push((i + 0.5) / fps);
  }
  return out;
}

/** Is there an element of the sorted list within +-w of t? */
function near(sorted: readonly number[], t: number, w: number): boolean {
  let lo = 0;
  let hi = sorted.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (sorted[mid] < t - w) lo = mid + 1;
    else hi = mid;
  }
  return lo < sorted.length && sorted[lo] <= t + w;
}

/**
 * Laugh-pulse sync (after BeatAlign): the share of vowel onsets followed within +-60 ms by a
 * torso-pitch velocity extremum, an extremum being a local max of |velocity| above 0.5 x the
 * episode's velocity sd. Two things make the plain share meaningless, so it is not the score:
 * - any oscillation has extrema, so the same motion is also scored with each episode's onset list
 *   circularly shifted (mod the duration) by random offsets: the chance rate; excess = hit - chance;
 * - frame-level capture noise puts an |v| maximum every few frames (~37/s on the simulated s3), and
 *   a shake at the 4-5 Hz pulse rate has two |v| maxima per cycle, less than 120 ms apart: either
 *   way every +-60 ms window holds one, hit and chance are both ~1 and the excess ~0 whatever the
 *   timing. Hence the velocity is first smoothed (centred 72 ms moving average: zero phase, gain
 *   >= 0.7 over 3-6 Hz, first null 14 Hz), and extrema are also counted per sign (forward /
 *   backward swing: one per cycle, a window covers about half of it, so the phase shows).
 * All three polarities are kept; the score is the excess at the polarity whose excess is larger in
 * the real motion (laughSystem), the same polarity for every system. Pooled over all onsets; the
 * caller passes the same Rng per episode for every system, so all are scored on the same shifts.
 */
export class PulseSync {
  readonly windowSeconds: number;
  readonly threshold: number;
  readonly shifts: number;
  readonly smoothSeconds: number;
  private onsets = 0;
  private hits: Record<Polarity, number> = { any: 0, forward: 0, backward: 0 };
  private chanceHits: Record<Polarity, number> = { any: 0, forward: 0, backward: 0 };

  constructor(opts: PulseSyncOptions = {}) {
    this.windowSeconds = opts.windowSeconds ?? 0.06;
    this.threshold = opts.threshold ?? 0.5;
    this.shifts = opts.shifts ?? 20;
    this.smoothSeconds = opts.smoothSeconds ?? 0.072;
  }

  /** velocity: the episode's torso-pitch velocity (forward differences); onsets in seconds. */
  add(velocity: ArrayLike<number>, fps: number, onsets: readonly number[], rng: Rng): void {
    const duration = (velocity.length + 1) / fps;
    const len = 2 * Math.floor((this.smoothSeconds * fps) / 2) + 1;
    const v = len > 1 ? centredMovingAverage(velocity, len >> 1) : Float64Array.from(velocity);
    const w = this.windowSeconds;
    const inside = onsets.filter((t) => t >= 0 && t < duration);
    const offsets = Array.from({ length: this.shifts }, () => rng.uniform(0, duration));
    for (const pol of POLARITIES) {
      const ext = velocityExtrema(v, fps, this.threshold, pol);
      for (const t of inside) if (near(ext, t, w)) this.hits[pol]++;
      for (const d of offsets)
        for (const t of inside) if (near(ext, (t + d) % duration, w)) this.chanceHits[pol]++;
    }
    this.onsets += inside.length;
  }

  result(): PulseSyncResult {
    const rates = (pol: Polarity): SyncRates => {
      const hitRate = this.onsets ? this.hits[pol] / this.onsets : Number.NaN;
      const chanceRate =
        this.onsets && this.shifts ? this.chanceHits[pol] / (this.onsets * this.shifts) : Number.NaN;
      return { hitRate, chanceRate, excess: hitRate - chanceRate };
    };
    return { onsets: this.onsets, any: rates('any'), forward: rates('forward'), backward: rates('backward') };
  }
}

/** The polarity scored: the signed one with the larger excess in the real motion. */
export function scoredPolarity(real: PulseSyncResult): 'forward' | 'backward' {
  return real.backward.excess > real.forward.excess ? 'backward' : 'forward';
}

/**
 * Metrics beyond the paper's three periodicity numbers, pooled over the test episodes of one
 * system (real motion, a model at a seed, a baseline):
 * - Welch PSD per stream and its log-spectral distance to the real one (dB, 0.5-15 Hz);
 * - velocity and acceleration distributions per stream, Wasserstein-1 to the real ones (deg/s,
 *   deg/s^2, and divided by the real distribution's std so streams are comparable);
 * - lagged correlation between audio energy (dB) and torso pitch velocity, +-0.5 s;
 * - head-torso lagged correlation of the velocities of each axis (pitch, yaw, roll), +-0.5 s;
 * - what laugh-metrics.ts reads from them (LaughMotion): within-episode sd, 3-6 Hz band power, the
 *   correlation peaks within +-0.3 s and the laugh-pulse sync of the torso pitch velocity.
 */
import { N_STREAMS, STREAMS } from '../core/streams.ts';
import type { Rng } from '../core/prng.ts';
import type { AudioFeatures, Motion } from '../core/types.ts';
import { type CorrelationPeak, curveRmsDifference, LaggedCorrelation, peakOf } from './cross-correlation.ts';
import { derivatives, wasserstein1 } from './distribution-distance.ts';
import {
  bandPower,
  PEAK_LAG_SECONDS,
  PooledSd,
  MOTION_BANDS,
  PULSE_BAND,
  PulseSync,
  type PulseSyncOptions,
  type PulseSyncResult,
  peakWithin,
} from './laugh-metrics.ts';
import { logSpectralDistance, type Psd, WelchAccumulator } from './spectral.ts';

const TORSO_PITCH = STREAMS.indexOf('torso_pitch');
const AXIS_PAIRS: [number, number][] = [
  [STREAMS.indexOf('head_pitch'), STREAMS.indexOf('torso_pitch')],
  [STREAMS.indexOf('head_yaw'), STREAMS.indexOf('torso_yaw')],
  [STREAMS.indexOf('head_roll'), STREAMS.indexOf('torso_roll')],
];
export const AXIS_NAMES = ['pitch', 'yaw', 'roll'] as const;

/** Energy below (loudest - 50 dB) is clamped, so silent frames (-300 dB) do not dominate the z-score. */
function clampedEnergy(f: AudioFeatures, n: number): Float64Array {
  let max = Number.NEGATIVE_INFINITY;
  for (let i = 0; i < n; i++) max = Math.max(max, f.energyDb[i] ?? Number.NEGATIVE_INFINITY);
  const out = new Float64Array(n);
  for (let i = 0; i < n; i++) out[i] = Math.max(f.energyDb[i] ?? max - 50, max - 50);
  return out;
}

export class MotionStats {
  readonly fps: number;
  readonly maxLag: number;
  readonly psd: WelchAccumulator[];
  readonly velocity: number[][];
  readonly acceleration: number[][];
  readonly energyTorso: LaggedCorrelation;
  readonly headTorso: LaggedCorrelation[];
  readonly sd: PooledSd[];
  readonly pulseSync: PulseSync;

  constructor(fps: number, maxLagSeconds = 0.5, pulse: PulseSyncOptions = {}) {
    this.fps = fps;
    this.maxLag = Math.round(maxLagSeconds * fps);
    this.psd = Array.from({ length: N_STREAMS }, () => new WelchAccumulator({ fs: fps, nperseg: 256 }));
    this.velocity = Array.from({ length: N_STREAMS }, () => []);
    this.acceleration = Array.from({ length: N_STREAMS }, () => []);
    this.energyTorso = new LaggedCorrelation(this.maxLag);
    this.headTorso = AXIS_PAIRS.map(() => new LaggedCorrelation(this.maxLag));
    this.sd = Array.from({ length: N_STREAMS }, () => new PooledSd());
    this.pulseSync = new PulseSync(pulse);
  }

  /**
   * pulse: the episode's vowel onsets (s) and the Rng of its chance shifts (the same for every
   * system, see PulseSync); without it the episode adds nothing to the pulse sync.
   */
  add(motion: Motion, features: AudioFeatures | null, pulse?: { onsets: readonly number[]; rng: Rng }): void {
    const vel: Float64Array[] = [];
    for (let c = 0; c < N_STREAMS; c++) {
      const x = motion.streams[c];
      this.psd[c].add(x);
      this.sd[c].add(x);
      const d = derivatives(x, motion.fps);
      vel.push(d.velocity);
      for (const v of d.velocity) this.velocity[c].push(v);
      for (const a of d.acceleration) this.acceleration[c].push(a);
    }
    if (features) {
      const n = Math.min(vel[TORSO_PITCH].length, features.energyDb.length);
      this.energyTorso.add(clampedEnergy(features, n), vel[TORSO_PITCH].subarray(0, n));
    }
    for (const [k, [h, t]] of AXIS_PAIRS.entries()) this.headTorso[k].add(vel[t], vel[h]);
    if (pulse) this.pulseSync.add(vel[TORSO_PITCH], motion.fps, pulse.onsets, pulse.rng);
  }

  spectra(): Psd[] {
    return this.psd.map((p) => p.result());
  }
}

export interface CorrelationSummary {
  /** r at lags -maxLag..maxLag (frames). */
  curve: number[];
  peakLagSeconds: number;
  peakR: number;
}

export interface MotionComparison {
  /** Log-spectral distance per stream (dB) and its mean. */
  lsd: number[];
  lsdMean: number;
  /** W1 of velocity/acceleration per stream, raw and divided by the real std; means over streams. */
  w1Velocity: number[];
  w1VelocityRel: number[];
  w1VelocityRelMean: number;
  w1Acceleration: number[];
  w1AccelerationRel: number[];
  w1AccelerationRelMean: number;
  /** Audio energy vs torso pitch velocity (torso follows energy at positive lags). */
  energyTorso: CorrelationSummary & { rmsToReal: number };
  /** Head vs torso velocity per axis (head follows torso at positive lags). */
  headTorso: (CorrelationSummary & { rmsToReal: number })[];
  headTorsoRmsMean: number;
}

function std(v: readonly number[]): number {
  if (v.length < 2) return 0;
  let m = 0;
  for (const x of v) m += x;
  m /= v.length;
  let s = 0;
  for (const x of v) s += (x - m) * (x - m);
  return Math.sqrt(s / (v.length - 1));
}

function summarize(r: Float64Array, maxLag: number, fps: number): CorrelationSummary {
  const p = peakOf(r, maxLag, fps);
  return { curve: Array.from(r), peakLagSeconds: p.lagSeconds, peakR: p.r };
}

const mean = (v: readonly number[]) => v.reduce((a, b) => a + b, 0) / v.length;

export function compareMotionStats(real: MotionStats, sys: MotionStats): MotionComparison {
  const rs = real.spectra();
  const ss = sys.spectra();
  const lsd = rs.map((r, c) => logSpectralDistance(r, ss[c]));
  const w1Velocity = real.velocity.map((v, c) => wasserstein1(v, sys.velocity[c]));
  const w1Acceleration = real.acceleration.map((v, c) => wasserstein1(v, sys.acceleration[c]));
  const w1VelocityRel = w1Velocity.map((w, c) => w / (std(real.velocity[c]) || 1));
  const w1AccelerationRel = w1Acceleration.map((w, c) => w / (std(real.acceleration[c]) || 1));
  const re = real.energyTorso.result();
  const se = sys.energyTorso.result();
  const headTorso = sys.headTorso.map((h, k) => {
    const rr = real.headTorso[k].result();
    const sr = h.result();
    return { ...summarize(sr, sys.maxLag, sys.fps), rmsToReal: curveRmsDifference(rr, sr) };
  });
  return {
    lsd,
    lsdMean: mean(lsd),
    w1Velocity,
    w1VelocityRel,
    w1VelocityRelMean: mean(w1VelocityRel),
    w1Acceleration,
    w1AccelerationRel,
    w1AccelerationRelMean: mean(w1AccelerationRel),
    energyTorso: { ...summarize(se, sys.maxLag, sys.fps), rmsToReal: curveRmsDifference(re, se) },
    headTorso,
    headTorsoRmsMean: mean(headTorso.map((h) => h.rmsToReal)),
  };
}

/** The real system's own correlation summaries (for the report). */
export function realCorrelations(real: MotionStats): {
  energyTorso: CorrelationSummary;
  headTorso: CorrelationSummary[];
} {
  return {
    energyTorso: summarize(real.energyTorso.result(), real.maxLag, real.fps),
    headTorso: real.headTorso.map((h) => summarize(h.result(), real.maxLag, real.fps)),
  };
}

/** One system's laugh-motion figures (absolute values; laugh-verdict.ts reads them against the real). */
export interface LaughMotion {
  /** Pooled within-episode sd per stream (deg). */
  sd: number[];
  /** Welch power in the 3-6 Hz pulse band per stream (deg^2). */
  bandPower: number[];
  /** Welch power per stream in each of MOTION_BANDS (deg^2): bandSplit[stream][band]. */
  bandSplit: number[][];
  /** Audio energy vs torso pitch velocity: peak within +-0.3 s (lag > 0: torso follows energy). */
  energyTorso: CorrelationPeak;
  /** Head vs torso velocity per axis (pitch, yaw, roll): peak within +-0.3 s (lag > 0: head follows torso). */
  headTorso: CorrelationPeak[];
  pulseSync: PulseSyncResult;
}

export function laughMotion(s: MotionStats, peakLagSeconds = PEAK_LAG_SECONDS): LaughMotion {
  const peak = (c: LaggedCorrelation) => peakWithin(c.result(), s.maxLag, s.fps, peakLagSeconds);
  const spectra = s.spectra();
  return {
    sd: s.sd.map((x) => x.result()),
    bandPower: spectra.map((p) => bandPower(p, PULSE_BAND[0], PULSE_BAND[1])),
    bandSplit: spectra.map((p) => MOTION_BANDS.map(([lo, hi]) => bandPower(p, lo, hi))),
    energyTorso: peak(s.energyTorso),
    headTorso: s.headTorso.map(peak),
    pulseSync: s.pulseSync.result(),
  };
}

/**
 * The respiratory drive shared by the sound and the motion, on a fine control grid (1 kHz by
 * default). Laughter is a sequence of expiratory pulses (abdominal and intercostal contractions,
 * one per syllable) during a bout, then an inhalation that refills the lungs (laughter-facts.md,
 * "Structure"). The voice renders each pulse as aspiration then voicing; the torso receives each
 * pulse as a forward jolt and each inhalation as a lift; the smoothed bout loudness drives the
 * backward lean. Both read the same arrays, so sound and motion are coupled physically, not by a
 * model.
 */
import type { LaughPlan, Pulse } from './laugh-structure.ts';

export interface RespiratoryDrive {
  /** Control rate (Hz). */
  rate: number;
  /** Expiratory pulse force, sum of pulse shapes x amplitude, >= 0. */
  exhale: Float64Array;
  /** Inspiratory flow, >= 0 (a half-sine per inhalation, peak = depth). */
  inhale: Float64Array;
  /** Bout loudness, smoothed (attack / release), in [0, 1]: the forced-exhalation effort. */
  effort: Float64Array;
  /** Relative lung volume (1 = rest): falls with each pulse, refilled by inhalations. */
  volume: Float64Array;
}

export interface RespirationParams {
  rateHz: number;
  effortAttackS: number;
  effortReleaseS: number;
  /** Volume spent per unit pulse-second, and regained per unit inhale-second. */
  volumePerPulse: number;
}

export const DEFAULT_RESPIRATION: RespirationParams = {
  rateHz: 1000,
  effortAttackS: 0.3,
  effortReleaseS: 0.6,
  volumePerPulse: 0.9,
};

/** Pressure shape of one expiratory pulse: raised-cosine rise to the peak, then fall; 0 outside. */
function pulseShape(p: Pulse, t: number): number {
  if (t <= p.start || t >= p.end) return 0;
  if (t < p.peak) return 0.5 - 0.5 * Math.cos((Math.PI * (t - p.start)) / (p.peak - p.start));
  return 0.5 + 0.5 * Math.cos((Math.PI * (t - p.peak)) / (p.end - p.peak));
}

export function buildDrive(
  plan: LaughPlan,
  params: RespirationParams = DEFAULT_RESPIRATION,
): RespiratoryDrive {
  const rate = params.rateHz;
  const n = Math.ceil(plan.duration * rate) + 1;
  const exhale = new Float64Array(n);
  const inhale = new Float64Array(n);
  const effortTarget = new Float64Array(n);
  for (const p of plan.pulses) {
    const i0 = Math.max(0, Math.floor(p.start * rate));
    const i1 = Math.min(n - 1, Math.ceil(p.end * rate));
    for (let i = i0; i <= i1; i++) exhale[i] += p.amplitude * pulseShape(p, i / rate);
  }
  for (const h of plan.inhalations) {
    const i0 = Math.max(0, Math.floor(h.start * rate));
    const i1 = Math.min(n - 1, Math.ceil(h.end * rate));
    for (let i = i0; i <= i1; i++) {
      const u = (i / rate - h.start) / (h.end - h.start);
      if (u > 0 && u < 1) inhale[i] += h.depth * Math.sin(Math.PI * u);
    }
  }
  for (const b of plan.bouts) {
    const i0 = Math.max(0, Math.floor(b.start * rate));
    const i1 = Math.min(n - 1, Math.ceil(b.end * rate));
    for (let i = i0; i <= i1; i++) effortTarget[i] = Math.max(effortTarget[i], b.loudness);
  }
  const effort = new Float64Array(n);
  const ka = 1 - Math.exp(-1 / (params.effortAttackS * rate));
  const kr = 1 - Math.exp(-1 / (params.effortReleaseS * rate));
  let e = 0;
  for (let i = 0; i < n; i++) {
    const x = effortTarget[i];
    e += (x > e ? ka : kr) * (x - e);
    effort[i] = e;
  }
  const volume = new Float64Array(n);
  let v = 1;
  for (let i = 0; i < n; i++) {
    v += (params.volumePerPulse * (inhale[i] * 1.2 * (1.15 - v) - exhale[i] * 0.6)) / rate;
    v = Math.min(1.15, Math.max(0.4, v));
    volume[i] = v;
  }
  return { rate, exhale, inhale, effort, volume };
}

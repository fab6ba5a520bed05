import type { Motion } from '../core/types.ts';
import { centredMovingAverage } from '../analysis/moving-average.ts';

/**
 * Shoulders and arms by rule (after Ding et al. 2017, who drive the shoulders from the torso and the
 * audio because laughter capture rarely has them). Pure numbers, no three.js: angles in degrees in
 * the character frame of src/core/streams.ts (pitch X, yaw Y, roll Z, Euler YXZ), one value per motion frame.
 *
 * Shoulder elevation, per side, is the sum of
 * - a shrug on each laugh pulse: the positive part of the 3-8 Hz band of the audio energy envelope
 *   (each "ha" is an energy burst at 4-6 Hz, and the shoulders jolt with it);
 * - the torso pitch shake in the same band (a backward jerk of the chest lifts the shoulders);
 * - an inhalation lift: the voice pauses inside a laugh bout (energy drops while the recent second was
 *   loud), plus the slow part of the torso's breathing (torso pitch minus its 0.6 s trend);
 * clamped to +-maxShoulderDeg. The right side gets a slightly smaller, slightly later copy, so the two
 * sides never move as one rigid bar. The pulses also roll the shoulders forward a little (a hunch).
 *
 * The arms hang from the shoulders (the skeleton carries them); the upper arms counter-rotate part of
 * the elevation so hands resting on the belly stay near it, and lag behind the shoulder and torso
 * through a damped spring (the secondary swing of a limb carried by a moving body); the forearms lag
 * the upper arms through a second, softer spring.
 */
export interface ShoulderRuleOptions {
  /** Overall gain (the page's expressiveness): 0 = still shoulders and arms. */
  gain: number;
  /** Shrug (degrees) per unit of band-passed energy pulse (the level runs 0..1 over energyRangeDb). */
  pulseDeg: number;
  /** The laugh-pulse band (Hz) for the energy envelope and the torso shake. */
  pulseBand: [number, number];
  /** dB below the episode's loud level (95th percentile) that map the energy level to 0..1. */
  energyRangeDb: number;
  /** Frames below this level (dB) count as silence whatever the episode's loudness. */
  silenceDb: number;
  /** Shoulder elevation per degree of band-passed torso pitch (sign: leaning back lifts). */
  torsoShakeGain: number;
  /** Elevation (degrees) while inhaling in a pause within a laugh bout. */
  inhaleDeg: number;
  /** Elevation per degree of slow torso breathing (torso pitch minus trend, minus the shake band). */
  breathingGain: number;
  /** Forward roll of the shoulders (degrees) per degree of pulse shrug. */
  hunchPerShrug: number;
  /** Right side relative to the left: gain and delay (s). */
  rightGain: number;
  rightDelay: number;
  /** Bounds (degrees). */
  maxShoulderDeg: number;
  maxArmDeg: number;
  /** Bound on the backward (+ pitch) swing of the arms: hands resting on the belly must not sink into it. */
  maxArmBackDeg: number;
  /** Fraction of the shoulder elevation the upper arm turns back (hands stay near the belly). */
  armCounter: number;
  /** Upper-arm spring: natural frequency (Hz) and damping ratio; swing = spring output minus its input. */
  armSpringHz: number;
  armDamping: number;
  /** Upper-arm swing gain on the lag behind the shoulder (roll) and the torso pitch (pitch). */
  armSwingGain: number;
  /** Forearm spring and gain on the lag behind the upper arm. */
  forearmSpringHz: number;
  forearmDamping: number;
  forearmSwingGain: number;
}

export const SHOULDER_RULE_DEFAULTS: Readonly<ShoulderRuleOptions> = Object.freeze({
  gain: 1,
  pulseDeg: 9,
  pulseBand: [3, 8] as [number, number],
  energyRangeDb: 30,
  silenceDb: 25,
  torsoShakeGain: 0.8,
  inhaleDeg: 3,
  breathingGain: 0.6,
  hunchPerShrug: 0.35,
  rightGain: 0.85,
  rightDelay: 0.024,
  maxShoulderDeg: 8,
  maxArmDeg: 12,
  maxArmBackDeg: 2.5,
  armCounter: 0.5,
  armSpringHz: 2.2,
  armDamping: 0.3,
  armSwingGain: 0.9,
  forearmSpringHz: 1.8,
  forearmDamping: 0.35,
  forearmSwingGain: 0.8,
});

/** The audio energy the rules follow (features from src/analysis: dB, on a frame grid). */
export interface EnergyEnvelope {
  energyDb: Float64Array;
  fps: number;
}

/** [pitch, yaw, roll] per frame, degrees. */
export type AngleTrack = [Float64Array, Float64Array, Float64Array];

export const ARM_ROLES = [
  'leftShoulder',
  'rightShoulder',
  'leftUpperArm',
  'rightUpperArm',
  'leftLowerArm',
  'rightLowerArm',
] as const;
export type ArmRole = (typeof ARM_ROLES)[number];

export interface ShoulderArmMotion {
  fps: number;
  tracks: Record<ArmRole, AngleTrack>;
  /** The left shoulder elevation before the side split (degrees), for plots and tests. */
  elevation: Float64Array;
}

/** RBJ biquad, run forward then backward (zero phase: the shrug lands on the pulse, not after it). */
function biquadZeroPhase(x: Float64Array, fps: number, hz: number, type: 'low' | 'high'): Float64Array {
  const w0 = (2 * Math.PI * Math.min(hz, 0.45 * fps)) / fps;
  const alpha = Math.sin(w0) / (2 * Math.SQRT1_2);
  const c = Math.cos(w0);
  const b0 = type === 'low' ? (1 - c) / 2 : (1 + c) / 2;
  const b1 = type === 'low' ? 1 - c : -(1 + c);
  const a0 = 1 + alpha;
  const a1 = -2 * c;
  const a2 = 1 - alpha;
  const run = (src: Float64Array, reverse: boolean): Float64Array => {
    const n = src.length;
    const out = new Float64Array(n);
    // Start from the edge value at steady state, so the edges do not ring.
    const edge = n > 0 ? src[reverse ? n - 1 : 0] : 0;
    const dc = type === 'low' ? edge : 0;
    let x1 = edge;
    let x2 = edge;
    let y1 = dc;
    let y2 = dc;
    for (let j = 0; j < n; j++) {
      const i = reverse ? n - 1 - j : j;
      const xi = src[i];
      const y = (b0 * xi + b1 * x1 + b0 * x2 - a1 * y1 - a2 * y2) / a0;
      x2 = x1;
      x1 = xi;
      y2 = y1;
      y1 = y;
      out[i] = y;
    }
    return out;
  };
  return run(run(x, false), true);
}

/** Zero-phase band-pass [lo, hi] Hz (second-order sections, forward-backward). */
export function bandPass(x: Float64Array, fps: number, lo: number, hi: number): Float64Array {
  return biquadZeroPhase(biquadZeroPhase(x, fps, lo, 'high'), fps, hi, 'low');
}

/** Trailing moving average (the last `len` frames): "was it loud a moment ago". */
function trailingAverage(x: Float64Array, len: number): Float64Array {
  const out = new Float64Array(x.length);
  let s = 0;
  for (let i = 0; i < x.length; i++) {
    s += x[i];
    if (i >= len) s -= x[i - len];
    out[i] = s / Math.min(i + 1, len);
  }
  return out;
}

/** Energy (dB) -> level 0..1 on the motion grid: 0 at silence, 1 at the episode's loud level. */
export function energyLevel(
  energy: EnergyEnvelope,
  fps: number,
  n: number,
  o: Pick<ShoulderRuleOptions, 'energyRangeDb' | 'silenceDb'> = SHOULDER_RULE_DEFAULTS,
): Float64Array {
  const src = energy.energyDb;
  const out = new Float64Array(n);
  if (src.length === 0) return out;
  const sorted = Float64Array.from(src).sort();
  const loud = sorted[Math.min(sorted.length - 1, Math.floor(0.95 * sorted.length))];
  const floor = Math.max(loud - o.energyRangeDb, o.silenceDb);
  const span = Math.max(1e-6, loud - floor);
  for (let k = 0; k < n; k++) {
    const x = Math.min(Math.max((k / fps) * energy.fps, 0), src.length - 1);
    const j = Math.floor(x);
    const f = x - j;
    const db = j + 1 < src.length ? src[j] * (1 - f) + src[j + 1] * f : src[j];
    out[k] = db < o.silenceDb ? 0 : Math.min(1, Math.max(0, (db - floor) / span));
  }
  return out;
}

/** A damped spring following `x`; returns the spring's position (lags and overshoots its input). */
function spring(x: Float64Array, fps: number, hz: number, zeta: number): Float64Array {
  const w = 2 * Math.PI * hz;
  const dt = 1 / fps;
  const out = new Float64Array(x.length);
  let p = x.length > 0 ? x[0] : 0;
  let v = 0;
  for (let i = 0; i < x.length; i++) {
    v += (w * w * (x[i] - p) - 2 * zeta * w * v) * dt;
    p += v * dt;
    out[i] = p;
  }
  return out;
}

const clamp = (x: number, m: number): number => Math.max(-m, Math.min(m, x));

function delayed(x: Float64Array, frames: number): Float64Array {
  const out = new Float64Array(x.length);
  for (let i = 0; i < x.length; i++) out[i] = x[Math.max(0, i - frames)];
  return out;
}

/**
 * The shoulder and arm angles for a motion (its torso streams) and, when known, the audio energy.
 * Without energy the shoulders follow the torso alone (shake and breathing).
 */
export function shoulderArmMotion(
  motion: Motion,
  energy: EnergyEnvelope | null,
  options: Partial<ShoulderRuleOptions> = {},
): ShoulderArmMotion {
  const o: ShoulderRuleOptions = { ...SHOULDER_RULE_DEFAULTS, ...options };
  const fps = motion.fps;
  const n = motion.streams[3]?.length ?? 0;
  const zero = (): AngleTrack => [new Float64Array(n), new Float64Array(n), new Float64Array(n)];
  const tracks = Object.fromEntries(ARM_ROLES.map((r) => [r, zero()])) as Record<ArmRole, AngleTrack>;
  const elevation = new Float64Array(n);
  if (n === 0 || o.gain === 0) return { fps, tracks, elevation };

  const [lo, hi] = o.pulseBand;
  const torsoPitch = motion.streams[3];
  const torsoShake = bandPass(torsoPitch, fps, lo, hi);
  const trend = centredMovingAverage(torsoPitch, Math.max(1, Math.round(0.3 * fps)));
  const pulse = new Float64Array(n);
  const inhale = new Float64Array(n);
  if (energy && energy.energyDb.length > 0) {
    const level = energyLevel(energy, fps, n, o);
    const band = bandPass(level, fps, lo, hi);
    for (let i = 0; i < n; i++) pulse[i] = Math.max(0, band[i]);
    // Inhaling: quiet now (0.1 s) while the last 1.2 s were loud.
    const now = centredMovingAverage(level, Math.max(1, Math.round(0.05 * fps)));
    const before = trailingAverage(level, Math.max(1, Math.round(1.2 * fps)));
    const raw = new Float64Array(n);
    for (let i = 0; i < n; i++) raw[i] = Math.max(0, before[i] - now[i]) * 2;
    const smooth = centredMovingAverage(raw, Math.max(1, Math.round(0.12 * fps)));
    for (let i = 0; i < n; i++) inhale[i] = Math.min(1, smooth[i]);
  }
  const hunch = new Float64Array(n);
  for (let i = 0; i < n; i++) {
    const slowBreath = torsoPitch[i] - trend[i] - torsoShake[i];
    const shrug = o.pulseDeg * pulse[i];
    const e =
      shrug - o.torsoShakeGain * torsoShake[i] + o.inhaleDeg * inhale[i] - o.breathingGain * slowBreath;
    elevation[i] = clamp(o.gain * e, o.maxShoulderDeg);
    hunch[i] = clamp(o.gain * o.hunchPerShrug * shrug, o.maxShoulderDeg);
  }
  const lag = Math.max(0, Math.round(o.rightDelay * fps));
  const body = new Float64Array(n);
  for (let i = 0; i < n; i++) body[i] = o.gain * (torsoPitch[i] - trend[i]);
  const right = (x: Float64Array) => delayed(x, lag).map((v) => v * o.rightGain);
  const sides = [
    { s: 'left', sign: 1, elev: elevation, hunch, bodyPitch: body },
    { s: 'right', sign: -1, elev: right(elevation), hunch: right(hunch), bodyPitch: right(body) },
  ] as const;
  for (const { s, sign, elev, hunch: hn, bodyPitch } of sides) {
    const sh = tracks[`${s}Shoulder`];
    const up = tracks[`${s}UpperArm`];
    const low = tracks[`${s}LowerArm`];
    // Roll + lifts the left (+X) side; yaw - brings the left side forward (mirrored on the right).
    for (let i = 0; i < n; i++) {
      sh[2][i] = sign * elev[i];
      sh[1][i] = -sign * hn[i];
    }
    // Relative to its parent, a limb that lags a spring behind its carrier turns by (spring - carrier):
    // the upper arm turns back part of the lift, then swings behind the shoulder roll and the torso pitch.
    const carried = new Float64Array(n);
    for (let i = 0; i < n; i++) carried[i] = elev[i] * (1 - o.armCounter);
    const armRoll = spring(carried, fps, o.armSpringHz, o.armDamping);
    const armPitch = spring(bodyPitch, fps, o.armSpringHz, o.armDamping);
    const swingRoll = new Float64Array(n);
    const swingPitch = new Float64Array(n);
    for (let i = 0; i < n; i++) {
      swingRoll[i] = o.armSwingGain * (armRoll[i] - carried[i]);
      swingPitch[i] = o.armSwingGain * (armPitch[i] - bodyPitch[i]);
      up[2][i] = sign * clamp(-o.armCounter * elev[i] + swingRoll[i], o.maxArmDeg);
      up[0][i] = Math.min(o.maxArmBackDeg, clamp(swingPitch[i], o.maxArmDeg));
    }
    const foreRoll = spring(swingRoll, fps, o.forearmSpringHz, o.forearmDamping);
    const forePitch = spring(swingPitch, fps, o.forearmSpringHz, o.forearmDamping);
    for (let i = 0; i < n; i++) {
      low[2][i] = sign * clamp(o.forearmSwingGain * (foreRoll[i] - swingRoll[i]), o.maxArmDeg);
      const fore = o.forearmSwingGain * (forePitch[i] - swingPitch[i]);
      low[0][i] = Math.min(o.maxArmBackDeg, clamp(fore, o.maxArmDeg));
    }
  }
  return { fps, tracks, elevation };
}

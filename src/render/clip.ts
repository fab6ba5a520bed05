import * as THREE from 'three';
import type { Motion } from '../core/types.ts';
import type { FaceTrack } from '../face/face-shapes.ts';
import { inbetweenWeight, type Rig, type RigBone, type Role } from './rig.ts';
import {
  ARM_ROLES,
  type EnergyEnvelope,
  type ShoulderRuleOptions,
  shoulderArmMotion,
} from './shoulder-rules.ts';

/**
 * Motion (6 angles, corpus convention) + face track -> an ordinary THREE.AnimationClip:
 * quaternion tracks for the torso, head, shoulder and arm bones, number tracks for the face.
 * Shoulders and arms come from the rules of shoulder-rules.ts (torso streams + audio energy).
 *
 * Rest-pose awareness: an angle delta D (Euler YXZ in the character frame: Y up, facing +Z) is
 * applied about the parent's rest axes, so a bone whose local frame is arbitrary still turns about
 * the character's axes: q_local = P⁻¹ · D · P · L, with P the parent's rest rotation in the rig
 * root's frame and L the bone's local rest rotation. For our character P = L = identity.
 */
export interface ClipOptions {
  name?: string;
  /**
   * Shoulder elevation (degrees) per degree of slow torso "breathing" (torso pitch minus its slow trend);
   * the same as shoulderRules.breathingGain.
   */
  shoulderGain?: number;
  /** The audio energy (e.g. AudioFeatures) the shoulders shrug with; without it they follow the torso only. */
  energy?: EnergyEnvelope | null;
  /** Gain on the rule-driven shoulders and arms (the page's expressiveness); default 1. */
  expressiveness?: number;
  /** Overrides of SHOULDER_RULE_DEFAULTS. */
  shoulderRules?: Partial<ShoulderRuleOptions>;
  /** Keyframe rate; the motion is resampled if it differs from motion.fps. Default: motion.fps. */
  fps?: number;
}

const DEG = Math.PI / 180;

/** Torso breathing: torso pitch minus a 0.6 s moving average (the pulses and inhalation lifts). */
export function breathing(torsoPitch: Float64Array, fps: number): Float64Array {
  const half = Math.max(1, Math.round(0.3 * fps));
  const n = torsoPitch.length;
  const out = new Float64Array(n);
  const prefix = new Float64Array(n + 1);
  for (let i = 0; i < n; i++) prefix[i + 1] = prefix[i] + torsoPitch[i];
  for (let i = 0; i < n; i++) {
    const a = Math.max(0, i - half);
    const b = Math.min(n, i + half + 1);
    out[i] = torsoPitch[i] - (prefix[b] - prefix[a]) / (b - a);
  }
  return out;
}

/** The rotation a rig bone takes for a character-frame delta given as Euler YXZ radians. */
export function boneQuaternion(
  rb: RigBone,
  pitch: number,
  yaw: number,
  roll: number,
  out = new THREE.Quaternion(),
): THREE.Quaternion {
  const d = new THREE.Quaternion().setFromEuler(new THREE.Euler(pitch, yaw, roll, 'YXZ'));
  const pInv = rb.parentRest.clone().invert();
  return out.copy(pInv).multiply(d).multiply(rb.parentRest).multiply(rb.rest);
}

function sampleStream(s: Float64Array, fps: number, t: number): number {
  const x = Math.min(Math.max(t * fps, 0), s.length - 1);
  const k = Math.floor(x);
  const f = x - k;
  return k + 1 < s.length ? s[k] * (1 - f) + s[k + 1] * f : s[k];
}

export function buildLaughClip(
  motion: Motion,
  face: FaceTrack | null,
  rig: Rig,
  options: ClipOptions = {},
): THREE.AnimationClip {
  const fps = options.fps ?? motion.fps;
  const n = motion.streams[0]?.length ?? 0;
  const duration = Math.max(n / motion.fps, face ? (face.values[0]?.length ?? 0) / face.fps : 0);
  const nk = Math.max(2, Math.round(duration * fps));
  const times = new Float32Array(nk);
  for (let k = 0; k < nk; k++) times[k] = k / fps;
  const tracks: THREE.KeyframeTrack[] = [];
  const at = (stream: number, t: number): number =>
    n === 0 ? 0 : sampleStream(motion.streams[stream], motion.fps, t);
  const q = new THREE.Quaternion();

  const addBone = (role: Role, angles: (t: number) => [number, number, number]): void => {
    const rb = rig.bones[role];
    if (!rb) return;
    const values = new Float32Array(nk * 4);
    for (let k = 0; k < nk; k++) {
      const [p, y, r] = angles(times[k]);
      boneQuaternion(rb, p * DEG, y * DEG, r * DEG, q).toArray(values, k * 4);
    }
    tracks.push(new THREE.QuaternionKeyframeTrack(`${rb.nodeId}.quaternion`, times, values));
  };
  addBone('torso', (t) => [at(3, t), at(4, t), at(5, t)]);
  addBone('head', (t) => [at(0, t), at(1, t), at(2, t)]);
  if (n > 0) {
    const rules = shoulderArmMotion(motion, options.energy ?? null, {
      ...(options.shoulderGain !== undefined ? { breathingGain: options.shoulderGain } : {}),
      ...options.shoulderRules,
      gain: (options.shoulderRules?.gain ?? 1) * (options.expressiveness ?? 1),
    });
    for (const role of ARM_ROLES) {
      const [p, y, r] = rules.tracks[role];
      addBone(role, (t) => [
        sampleStream(p, rules.fps, t),
        sampleStream(y, rules.fps, t),
        sampleStream(r, rules.fps, t),
      ]);
    }
  }

  if (face) {
    for (const fb of rig.face) {
      const i = face.names.indexOf(fb.shape);
      if (i < 0) continue;
      const src = face.values[i];
      const values = new Float32Array(nk);
      for (let k = 0; k < nk; k++) {
        const x = Math.min(Math.max(times[k] * face.fps, 0), src.length - 1);
        const j = Math.floor(x);
        const f = x - j;
        const v = j + 1 < src.length ? src[j] * (1 - f) + src[j + 1] * f : src[j];
        const w = Math.min(1, Math.max(0, v * fb.gain));
        values[k] = fb.inbetween ? inbetweenWeight(w) : w;
      }
      tracks.push(new THREE.NumberKeyframeTrack(fb.track, times, values));
    }
  }
  return new THREE.AnimationClip(options.name ?? 'laugh', duration, tracks);
}

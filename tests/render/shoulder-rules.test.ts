import * as THREE from 'three';
import { describe, expect, it } from 'vitest';
import type { Motion } from '../../src/core/types.ts';
import { buildCharacter } from '../../src/render/character.ts';
import { buildLaughClip } from '../../src/render/clip.ts';
import { rigFromObject } from '../../src/render/rig.ts';
import {
  ARM_ROLES,
  bandPass,
  energyLevel,
  SHOULDER_RULE_DEFAULTS,
  shoulderArmMotion,
} from '../../src/render/shoulder-rules.ts';

const FPS = 125;
const DEG = Math.PI / 180;

/** A still body (all angles 0) for `seconds`. */
function still(seconds: number): Motion {
  const n = Math.round(seconds * FPS);
  return { fps: FPS, streams: Array.from({ length: 6 }, () => new Float64Array(n)) };
}

/** Energy in dB: silence (-300, Praat's floor) outside [a, b] s, 4.5 Hz "ha" bursts inside. */
function laughEnergy(seconds: number, a: number, b: number, pulsed = true): Float64Array {
  const n = Math.round(seconds * FPS);
  const e = new Float64Array(n).fill(-300);
  for (let k = 0; k < n; k++) {
    const t = k / FPS;
    if (t < a || t > b) continue;
    const ph = (t * 4.5) % 1;
    e[k] = pulsed ? (ph < 0.45 ? 78 : 52) : 75;
  }
  return e;
}

const range = (x: Float64Array, from = 0, to = x.length): number => {
  let lo = Number.POSITIVE_INFINITY;
  let hi = Number.NEGATIVE_INFINITY;
  for (let i = Math.round(from); i < Math.round(to); i++) {
    lo = Math.min(lo, x[i]);
    hi = Math.max(hi, x[i]);
  }
  return hi - lo;
};

describe('shoulder and arm rules', () => {
  it('documents every option in one defaults object', () => {
    expect(SHOULDER_RULE_DEFAULTS.gain).toBe(1);
    expect(SHOULDER_RULE_DEFAULTS.pulseBand).toEqual([3, 8]);
    expect(Object.isFrozen(SHOULDER_RULE_DEFAULTS)).toBe(true);
  });

  it('band-passes with zero phase: a 5 Hz wave passes in place, DC and 0.3 Hz do not', () => {
    const n = 5 * FPS;
    const x = Float64Array.from({ length: n }, (_, k) => 2 + Math.sin(2 * Math.PI * 5 * (k / FPS)));
    const y = bandPass(x, FPS, 3, 8);
    const mid = y.slice(FPS, 4 * FPS);
    expect(range(mid) / 2).toBeGreaterThan(0.7);
    // In phase: the filtered peak sits on the input peak.
    let best = 0;
    for (let k = FPS; k < FPS + 25; k++) if (y[k] > y[best]) best = k;
    expect(Math.abs(Math.sin(2 * Math.PI * 5 * (best / FPS)) - 1)).toBeLessThan(0.05);
    const slow = Float64Array.from({ length: n }, (_, k) => Math.sin(2 * Math.PI * 0.3 * (k / FPS)));
    expect(range(bandPass(slow, FPS, 3, 8).slice(FPS, 4 * FPS)) / 2).toBeLessThan(0.05);
  });

  it('maps energy to a 0..1 level: silence is 0 whatever the loudness', () => {
    const e = laughEnergy(3, 1, 2);
    const level = energyLevel({ energyDb: e, fps: FPS }, FPS, e.length);
    expect(level[10]).toBe(0);
    expect(Math.max(...level)).toBeCloseTo(1, 5);
    expect(Math.min(...level)).toBe(0);
  });

  it('makes a track for every shoulder and arm role', () => {
    const r = shoulderArmMotion(still(2), { energyDb: laughEnergy(2, 0.5, 1.5), fps: FPS });
    expect(Object.keys(r.tracks).sort()).toEqual([...ARM_ROLES].sort());
    for (const role of ARM_ROLES) for (const s of r.tracks[role]) expect(s.length).toBe(2 * FPS);
  });

  it('shrugs with the energy pulses of a laugh, at the pulse rate, and rests in silence', () => {
    const seconds = 5;
    const energy = { energyDb: laughEnergy(seconds, 1, 3.5), fps: FPS };
    const r = shoulderArmMotion(still(seconds), energy);
    const lift = r.tracks.leftShoulder[2];
    // During the bout: a few degrees of shrug.
    expect(range(lift, 1.5 * FPS, 3 * FPS)).toBeGreaterThan(2);
    // ... at the 4.5 Hz pulse rate: about 4.5 maxima per second.
    let peaks = 0;
    for (let k = Math.round(1.5 * FPS) + 1; k < 3 * FPS - 1; k++)
      if (lift[k] > lift[k - 1] && lift[k] >= lift[k + 1]) peaks++;
    expect(peaks).toBeGreaterThanOrEqual(5);
    expect(peaks).toBeLessThanOrEqual(9);
    // Before the laugh: still (the zero-phase filters ring a little ahead of the onset).
    expect(range(lift, 0, 0.6 * FPS)).toBeLessThan(0.1);
    // Left and right differ a little (gain and delay), mirrored in sign.
    const right = r.tracks.rightShoulder[2];
    let same = 0;
    let diff = 0;
    for (let k = Math.round(1.5 * FPS); k < 3 * FPS; k++) {
      same += lift[k] * -right[k];
      diff += Math.abs(lift[k] + right[k]);
    }
    expect(same).toBeGreaterThan(0);
    expect(diff / (1.5 * FPS)).toBeGreaterThan(0.05);
    // An unpulsed, steady voice does not shrug (only its onset and end do).
    const steady = shoulderArmMotion(still(seconds), {
      energyDb: laughEnergy(seconds, 1, 3.5, false),
      fps: FPS,
    });
    expect(range(steady.tracks.leftShoulder[2], 1.8 * FPS, 3.2 * FPS)).toBeLessThan(0.2);
  });

  it('lifts the shoulders on the inhalation after a bout', () => {
    const seconds = 5;
    const r = shoulderArmMotion(still(seconds), { energyDb: laughEnergy(seconds, 0.5, 2.5), fps: FPS });
    const lift = r.tracks.leftShoulder[2];
    const after = lift.slice(Math.round(2.7 * FPS), Math.round(3.2 * FPS));
    expect(Math.min(...after)).toBeGreaterThan(0.5);
    // and lowers them again once the laugh is long over
    expect(Math.abs(lift[lift.length - 1])).toBeLessThan(0.2);
  });

  it('follows the torso shake without audio, and the arms swing behind', () => {
    const m = still(4);
    for (let k = 0; k < m.streams[3].length; k++) m.streams[3][k] = 2 * Math.sin(2 * Math.PI * 5 * (k / FPS));
    const r = shoulderArmMotion(m, null);
    expect(range(r.tracks.leftShoulder[2], FPS, 3 * FPS)).toBeGreaterThan(1.5);
    expect(range(r.tracks.leftUpperArm[0], FPS, 3 * FPS)).toBeGreaterThan(0.5);
    expect(range(r.tracks.leftLowerArm[0], FPS, 3 * FPS)).toBeGreaterThan(0.2);
  });

  it('is still at silence with a still body, and at gain 0 whatever the input', () => {
    const quiet = shoulderArmMotion(still(3), { energyDb: new Float64Array(3 * FPS).fill(-300), fps: FPS });
    const loud = still(3);
    for (let k = 0; k < loud.streams[3].length; k++) loud.streams[3][k] = 5 * Math.sin(k / 10);
    const off = shoulderArmMotion(loud, { energyDb: laughEnergy(3, 0.5, 2.5), fps: FPS }, { gain: 0 });
    for (const r of [quiet, off])
      for (const role of ARM_ROLES) for (const s of r.tracks[role]) expect(range(s)).toBe(0);
  });

  it('keeps every angle within its bound, even for a violent torso and gain 4', () => {
    const m = still(4);
    for (let k = 0; k < m.streams[3].length; k++)
      m.streams[3][k] = 25 * Math.sin(2 * Math.PI * 5 * (k / FPS));
    const r = shoulderArmMotion(m, { energyDb: laughEnergy(4, 0.5, 3.5), fps: FPS }, { gain: 4 });
    for (const role of ARM_ROLES) {
      const bound = role.endsWith('Shoulder')
        ? SHOULDER_RULE_DEFAULTS.maxShoulderDeg
        : SHOULDER_RULE_DEFAULTS.maxArmDeg;
      for (const s of r.tracks[role])
        for (const v of s) expect(Math.abs(v)).toBeLessThanOrEqual(bound + 1e-9);
    }
    // Arms hanging in front of the belly swing backwards (+ pitch) only a little.
    for (const role of ['leftUpperArm', 'rightLowerArm'] as const)
      expect(Math.max(...r.tracks[role][0])).toBeLessThanOrEqual(SHOULDER_RULE_DEFAULTS.maxArmBackDeg + 1e-9);
  });

  it('reaches the bones through buildLaughClip, scaled by expressiveness', () => {
    const ch = buildCharacter();
    const rig = rigFromObject(ch.root);
    for (const role of ARM_ROLES) expect(rig.bones[role]?.bone.name).toBe(role);
    const energy = { energyDb: laughEnergy(4, 0.5, 3.5), fps: FPS };
    const spanOf = (expressiveness: number) => {
      const clip = buildLaughClip(still(4), null, rig, { energy, expressiveness });
      const names = clip.tracks.map((t) => t.name);
      for (const role of ARM_ROLES) expect(names).toContain(`${role}.quaternion`);
      const mixer = new THREE.AnimationMixer(ch.root);
      mixer.clipAction(clip).play();
      const rolls: number[] = [];
      for (let t = 1; t < 3; t += 0.02) {
        mixer.setTime(t);
        rolls.push(new THREE.Euler().setFromQuaternion(ch.bones.leftShoulder.quaternion, 'YXZ').z / DEG);
      }
      mixer.stopAllAction();
      mixer.uncacheRoot(ch.root);
      return Math.max(...rolls) - Math.min(...rolls);
    };
    const one = spanOf(1);
    expect(one).toBeGreaterThan(2);
    expect(spanOf(0)).toBeLessThan(1e-6);
    expect(spanOf(0.5)).toBeCloseTo(one / 2, 1);
  });
});

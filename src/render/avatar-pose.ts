import * as THREE from 'three';
import { normalizeBoneName, type Rig } from './rig.ts';

/**
 * Which way an avatar faces and how it stands, read from its rest pose, and the rest-pose fixes a
 * laugh needs: a head that faces where the body does, and arms hanging relaxed instead of a T/A-pose.
 * Everything is in world coordinates of the avatar as loaded (call before it is turned or scaled).
 */
export type FacingCue = 'sides' | 'toes' | 'face' | 'none';

export interface BodyFrame {
  /** Hips -> head (unit). */
  up: THREE.Vector3;
  /** The way the body faces, perpendicular to `up` (unit). */
  forward: THREE.Vector3;
  /** What `forward` was read from: left/right bone pairs, the toes, the face (eyes or morphing mesh). */
  cue: FacingCue;
  /** The way the face alone looks (eye bones or where the expression morphs move), if it could be read. */
  face: THREE.Vector3 | null;
}

const CANDIDATES = {
  hips: ['hips', 'pelvis', 'hip'],
  leftFoot: ['leftfoot', 'footl', 'lfoot'],
  rightFoot: ['rightfoot', 'footr', 'rfoot'],
  leftToe: ['lefttoebase', 'lefttoe', 'lefttoes', 'toel', 'toesl', 'ltoe', 'toebasel'],
  rightToe: ['righttoebase', 'righttoe', 'righttoes', 'toer', 'toesr', 'rtoe', 'toebaser'],
  leftEye: ['lefteye', 'eyel', 'leye', 'eyeleft'],
  rightEye: ['righteye', 'eyer', 'reye', 'eyeright'],
};

function findNode(root: THREE.Object3D, names: string[]): THREE.Object3D | undefined {
  const all: THREE.Object3D[] = [];
  root.traverse((o) => all.push(o));
  for (const n of names) {
    const hit = all.find((o) => normalizeBoneName(o.name) === n);
    if (hit) return hit;
  }
  return undefined;
}

const worldPos = (o: THREE.Object3D) => o.getWorldPosition(new THREE.Vector3());

/** `v` with its component along unit `up` removed, normalized; null when (nearly) parallel to up. */
function across(v: THREE.Vector3, up: THREE.Vector3): THREE.Vector3 | null {
  const h = v.clone().addScaledVector(up, -v.dot(up));
  return h.length() > 1e-6 * Math.max(1, v.length()) ? h.normalize() : null;
}

/** A foot's toe: a toe bone, else the foot's child farthest from it (often a `_end` node). */
function toeOf(root: THREE.Object3D, foot: THREE.Object3D, toeNames: string[]): THREE.Object3D | undefined {
  const named = findNode(foot, toeNames) ?? findNode(root, toeNames);
  if (named) return named;
  const p = worldPos(foot);
  let best: THREE.Object3D | undefined;
  let far = 0;
  for (const c of foot.children) {
    const d = worldPos(c).distanceTo(p);
    if (d > far) {
      far = d;
      best = c;
    }
  }
  return best;
}

/**
 * Where a head's expression morphs move vertices (delta-weighted centroid, world), or null. The
 * face is where the expressions act, whatever the bones' local axes are.
 */
function morphCentroid(root: THREE.Object3D): THREE.Vector3 | null {
  const sum = new THREE.Vector3();
  let weight = 0;
  const v = new THREE.Vector3();
  root.updateMatrixWorld(true);
  root.traverse((o) => {
    const mesh = o as THREE.Mesh;
    const morphs = mesh.isMesh ? mesh.geometry.morphAttributes.position : undefined;
    if (!morphs?.length) return;
    const pos = mesh.geometry.getAttribute('position');
    const relative = mesh.geometry.morphTargetsRelative;
    const step = Math.max(1, Math.floor(pos.count / 4000));
    for (let i = 0; i < pos.count; i += step) {
      let d = 0;
      for (const m of morphs) {
        const dx = m.getX(i) - (relative ? 0 : pos.getX(i));
        const dy = m.getY(i) - (relative ? 0 : pos.getY(i));
        const dz = m.getZ(i) - (relative ? 0 : pos.getZ(i));
        d += Math.hypot(dx, dy, dz);
      }
      if (d <= 0) continue;
      v.fromBufferAttribute(pos, i);
      if ((mesh as THREE.SkinnedMesh).isSkinnedMesh) (mesh as THREE.SkinnedMesh).applyBoneTransform(i, v);
      v.applyMatrix4(mesh.matrixWorld);
      sum.addScaledVector(v, d);
      weight += d;
    }
  });
  return weight > 0 ? sum.divideScalar(weight) : null;
}

/**
 * Up from hips to head; forward from the left/right pairs (shoulders, upper arms, feet, eyes:
 * forward = left x up, for a figure whose left side is its own left), else the toes, else the face.
 */
export function bodyFrame(root: THREE.Object3D, rig: Rig): BodyFrame {
  root.updateMatrixWorld(true);
  const head = rig.bones.head?.bone;
  const hips = findNode(root, CANDIDATES.hips) ?? rig.bones.torso?.bone;
  let up = new THREE.Vector3(0, 1, 0);
  if (head && hips && head !== hips) {
    const d = worldPos(head).sub(worldPos(hips));
    if (d.length() > 1e-6) up = d.normalize();
  }
  const pairs: [THREE.Object3D | undefined, THREE.Object3D | undefined][] = [
    [rig.bones.leftUpperArm?.bone, rig.bones.rightUpperArm?.bone],
    [rig.bones.leftShoulder?.bone, rig.bones.rightShoulder?.bone],
    [findNode(root, CANDIDATES.leftFoot), findNode(root, CANDIDATES.rightFoot)],
    [findNode(root, CANDIDATES.leftEye), findNode(root, CANDIDATES.rightEye)],
  ];
  let forward: THREE.Vector3 | null = null;
  let cue: FacingCue = 'none';
  for (const [l, r] of pairs) {
    if (!l || !r) continue;
    const left = worldPos(l).sub(worldPos(r));
    const f = across(left.clone().cross(up), up);
    if (f && left.length() > 1e-4) {
      forward = f;
      cue = 'sides';
      break;
    }
  }
  if (!forward) {
    const toes = new THREE.Vector3();
    for (const [footNames, toeNames] of [
      [CANDIDATES.leftFoot, CANDIDATES.leftToe],
      [CANDIDATES.rightFoot, CANDIDATES.rightToe],
    ]) {
      const foot = findNode(root, footNames);
      const toe = foot && toeOf(root, foot, toeNames);
      if (foot && toe) toes.add(worldPos(toe).sub(worldPos(foot)));
    }
    const f = across(toes, up);
    if (f) {
      forward = f;
      cue = 'toes';
    }
  }
  let face: THREE.Vector3 | null = null;
  if (head) {
    const le = findNode(root, CANDIDATES.leftEye);
    const re = findNode(root, CANDIDATES.rightEye);
    const target =
      le && re
        ? worldPos(le).add(worldPos(re)).multiplyScalar(0.5)
        : (morphCentroid(head) ?? morphCentroid(root));
    if (target) face = across(target.sub(worldPos(head)), up);
  }
  if (!forward && face) {
    forward = face.clone();
    cue = 'face';
  }
  return {
    up,
    forward: forward ?? across(new THREE.Vector3(0, 0, 1), up) ?? new THREE.Vector3(0, 0, 1),
    cue,
    face,
  };
}

/**
 * The turn about +Y (radians) that makes `forward` face +Z, the camera, after `up` is stood upright;
 * snapped to a quarter turn when within 15 degrees of one (rigs face an axis).
 */
export function facingYaw(frame: BodyFrame): number {
  const upright = new THREE.Quaternion().setFromUnitVectors(frame.up, new THREE.Vector3(0, 1, 0));
  const f = frame.forward.clone().applyQuaternion(upright);
  let yaw = -Math.atan2(f.x, f.z);
  const quarter = Math.round(yaw / (Math.PI / 2)) * (Math.PI / 2);
  if (Math.abs(yaw - quarter) < (15 * Math.PI) / 180) yaw = quarter;
  // -0 and +-pi as 0 and pi.
  yaw = Math.atan2(Math.sin(yaw), Math.cos(yaw));
  return Math.abs(yaw) < 1e-9 ? 0 : yaw;
}

/** Stands `frame.up` upright and turns by `yaw` about +Y. */
export function standQuaternion(frame: BodyFrame, yaw: number): THREE.Quaternion {
  const upright = new THREE.Quaternion().setFromUnitVectors(frame.up, new THREE.Vector3(0, 1, 0));
  return new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(0, 1, 0), yaw).multiply(upright);
}

/** Turns `bone` by the world rotation `r` (its children follow). */
function rotateWorld(bone: THREE.Object3D, r: THREE.Quaternion): void {
  bone.updateWorldMatrix(true, false);
  const world = bone.getWorldQuaternion(new THREE.Quaternion());
  const parent = bone.parent
    ? bone.parent.getWorldQuaternion(new THREE.Quaternion())
    : new THREE.Quaternion();
  bone.quaternion.copy(parent.invert().multiply(r).multiply(world));
  bone.updateMatrixWorld(true);
}

/**
 * A head whose face looks more than 100 degrees away from the body's forward in the rest pose (a
 * rig whose head bone rests turned round; its clips turn it back) is turned about `up` to face
 * forward (by exactly half a turn when it is within 20 degrees of one). Returns the turn in degrees
 * (0 when nothing was done).
 */
export function faceHeadForward(rig: Rig, frame: BodyFrame): number {
  const head = rig.bones.head?.bone;
  if (!head || !frame.face || frame.cue === 'face') return 0;
  const cos = THREE.MathUtils.clamp(frame.face.dot(frame.forward), -1, 1);
  if (Math.acos(cos) < (100 * Math.PI) / 180) return 0;
  const sign = Math.sign(frame.face.clone().cross(frame.forward).dot(frame.up)) || 1;
  // The face's own centre is seldom exactly on the head's axis: a turn near half a turn is half a turn.
  const raw = Math.acos(cos);
  const angle = sign * (raw > (160 * Math.PI) / 180 ? Math.PI : raw);
  rotateWorld(head, new THREE.Quaternion().setFromAxisAngle(frame.up, angle));
  frame.face = frame.forward.clone();
  return (angle * 180) / Math.PI;
}

/** How far the relaxed arms hang from straight down: upper arms out, forearms forward (degrees). */
const RELAXED_ARMS = { upperOut: 12, upperForward: 6, foreForward: 38, foreIn: 12, minChange: 25 };

/** The first child of `bone` that lies away from it (the next joint down the chain). */
function nextJoint(bone: THREE.Object3D): THREE.Object3D | undefined {
  const p = worldPos(bone);
  let best: THREE.Object3D | undefined;
  let far = 0;
  for (const c of bone.children) {
    if (!(c as THREE.Bone).isBone && c.type !== 'Object3D') continue;
    const d = worldPos(c).distanceTo(p);
    if (d > far) {
      far = d;
      best = c;
    }
  }
  return best;
}

/** Aims the segment bone -> joint along `dir` (unit, world) with the smallest turn; returns the turn (deg). */
function aim(bone: THREE.Object3D, joint: THREE.Object3D, dir: THREE.Vector3): number {
  const cur = worldPos(joint).sub(worldPos(bone));
  if (cur.length() < 1e-6) return 0;
  const r = new THREE.Quaternion().setFromUnitVectors(cur.normalize(), dir);
  rotateWorld(bone, r);
  return (2 * Math.acos(Math.min(1, Math.abs(r.w))) * 180) / Math.PI;
}

/**
 * Lowers arms held out (T- or A-pose: the upper arm more than `minChange` degrees from the relaxed
 * direction) to hang at the sides with the forearms a little forward, as a person stands before
 * laughing. Returns the sides that were changed.
 */
export function relaxArms(rig: Rig, frame: BodyFrame, angles = RELAXED_ARMS): ('left' | 'right')[] {
  const deg = Math.PI / 180;
  const left = frame.up.clone().cross(frame.forward).normalize();
  const down = frame.up.clone().negate();
  const changed: ('left' | 'right')[] = [];
  for (const side of ['left', 'right'] as const) {
    const upper = rig.bones[`${side}UpperArm`]?.bone;
    const lower = rig.bones[`${side}LowerArm`]?.bone;
    if (!upper || !lower) continue;
    const out = side === 'left' ? left : left.clone().negate();
    const upperDir = down
      .clone()
      .multiplyScalar(Math.cos(angles.upperOut * deg))
      .addScaledVector(out, Math.sin(angles.upperOut * deg))
      .addScaledVector(frame.forward, Math.sin(angles.upperForward * deg))
      .normalize();
    const cur = worldPos(lower).sub(worldPos(upper)).normalize();
    if (Math.acos(THREE.MathUtils.clamp(cur.dot(upperDir), -1, 1)) < angles.minChange * deg) continue;
    aim(upper, lower, upperDir);
    const hand = nextJoint(lower);
    if (hand) {
      const foreDir = down
        .clone()
        .multiplyScalar(Math.cos(angles.foreForward * deg))
        .addScaledVector(frame.forward, Math.sin(angles.foreForward * deg))
        .addScaledVector(out, -Math.sin(angles.foreIn * deg))
        .normalize();
      aim(lower, hand, foreDir);
    }
    changed.push(side);
  }
  return changed;
}

/**
 * A BVH rig and the six corpus angles (src/core/streams.ts): which joints carry the torso and head
 * (BvhMapping), the angles of a parsed file (bvhToMotion) and a file of a motion (motionToBvh).
 */
import { FormatError } from '../core/errors.ts';
import { FPS, N_STREAMS } from '../core/streams.ts';
import type { Motion } from '../core/types.ts';
import type { Bvh, BvhChannel, BvhJoint } from './bvh.ts';
import { resampleUniform } from './resample.ts';
import {
  type Axis,
  axisRotation,
  type EulerOrder,
  eulerToMatrix,
  identity,
  type Mat3,
  matrixToEuler,
  multiply,
  rotateLocal,
  transpose,
} from './rotation.ts';

/**
 * Which joints carry the corpus angles. Torso = composition of the local rotations of the joints on
 * the path from `pelvis` (exclusive) down to `torso` (inclusive): e.g. Spine * Spine1 * Spine2.
 * Head = the same from `torso` (exclusive) to `head` (inclusive): e.g. Neck * Head.
 */
export interface BvhMapping {
  name: string;
  pelvis: string;
  torso: string;
  head: string;
}

/** Tried in this order; names also match without a namespace prefix ("mixamorig:") and case-insensitively. */
export const DEFAULT_BVH_MAPPINGS: readonly BvhMapping[] = [
  { name: 'mixamo', pelvis: 'mixamorig:Hips', torso: 'mixamorig:Spine2', head: 'mixamorig:Head' },
  { name: 'cmu', pelvis: 'Hips', torso: 'Spine1', head: 'Head' },
  { name: 'generic', pelvis: 'Hips', torso: 'Chest', head: 'Head' },
  { name: 'laughmotion', pelvis: 'Hips', torso: 'Spine', head: 'Head' },
];

/** Direction the rig's character faces in its rest pose (the corpus convention is +Z, Y up). */
export type BvhFacing = '+Z' | '-Z' | '+X' | '-X';

export interface BvhToMotionOptions {
  /** One mapping, or a list to try in order (default DEFAULT_BVH_MAPPINGS). */
  mapping?: BvhMapping | readonly BvhMapping[];
  /** Output rate, default 125 fps. */
  fps?: number;
  facing?: BvhFacing;
  /** File name for errors. */
  file?: string;
}

function stripNamespace(name: string): string {
  const k = name.lastIndexOf(':');
  return (k >= 0 ? name.slice(k + 1) : name).toLowerCase();
}

/** Index of a joint by exact name, else by name without namespace, case-insensitively (-1 if none). */
function findJoint(bvh: Bvh, name: string): number {
  const exact = bvh.joints.findIndex((j) => j.name === name);
  if (exact >= 0) return exact;
  const bare = stripNamespace(name);
  return bvh.joints.findIndex((j) => stripNamespace(j.name) === bare);
}

/** Joints from `ancestor` (exclusive) down to `joint` (inclusive), root to leaf; null if not below it. */
function chainBetween(bvh: Bvh, ancestor: number, joint: number): number[] | null {
  const chain: number[] = [];
  let j = joint;
  while (j >= 0 && j !== ancestor) {
    chain.push(j);
    j = bvh.joints[j].parent;
  }
  return j === ancestor && chain.length > 0 ? chain.reverse() : null;
}

/** Pick the first mapping whose three joints exist and form a pelvis > torso > head chain. */
function resolveMapping(
  bvh: Bvh,
  mapping: BvhMapping | readonly BvhMapping[] = DEFAULT_BVH_MAPPINGS,
  file = 'bvh',
): { mapping: BvhMapping; torsoChain: number[]; headChain: number[] } {
  const candidates: readonly BvhMapping[] = Array.isArray(mapping) ? mapping : [mapping as BvhMapping];
  const tried: string[] = [];
  for (const m of candidates) {
    const p = findJoint(bvh, m.pelvis);
    const t = findJoint(bvh, m.torso);
    const h = findJoint(bvh, m.head);
    tried.push(`${m.name} (${m.pelvis} > ${m.torso} > ${m.head})`);
    if (p < 0 || t < 0 || h < 0) continue;
    const torsoChain = chainBetween(bvh, p, t);
    const headChain = chainBetween(bvh, t, h);
    if (torsoChain && headChain) return { mapping: m, torsoChain, headChain };
  }
  throw new FormatError(
    file,
    'HIERARCHY',
    `joints of a known rig: ${tried.join('; ')}`,
    `joints ${bvh.joints
      .slice(0, 30)
      .map((j) => j.name)
      .join(', ')}${bvh.joints.length > 30 ? ', ...' : ''}`,
  );
}

const FACING_YAW: Record<BvhFacing, number> = { '+Z': 0, '-Z': 180, '+X': 90, '-X': -90 };

/** Local rotation of joint `j` in frame `f`: the product of its rotation channels in file order. */
function jointRotation(bvh: Bvh, j: number, f: number): Mat3 {
  const joint = bvh.joints[j];
  const m = identity();
  const base = f * bvh.channelCount + joint.channelStart;
  for (let c = 0; c < joint.channels.length; c++) {
    const ch = joint.channels[c];
    if (ch.endsWith('rotation')) rotateLocal(m, ch[0] as Axis, bvh.data[base + c]);
  }
  return m;
}

/**
 * The six corpus angles of a BVH, resampled to `fps` (default 125): torso relative to the pelvis
 * and head relative to the torso, each decomposed as Euler YXZ (src/core/streams.ts).
 */
export function bvhToMotion(bvh: Bvh, options: BvhToMotionOptions = {}): Motion {
  const file = options.file ?? 'bvh';
  const fps = options.fps ?? FPS;
  const { torsoChain, headChain } = resolveMapping(bvh, options.mapping, file);
  // A rig facing another way: express its rotations in the +Z-facing frame, R' = B^T R B with B the
  // yaw that turns +Z onto the rig's forward direction.
  const yaw = FACING_YAW[options.facing ?? '+Z'];
  const basis = yaw === 0 ? null : axisRotation('Y', yaw);
  const basisT = basis ? transpose(basis) : null;
  const n = bvh.frameCount;
  const src = Array.from({ length: N_STREAMS }, () => new Float64Array(n));
  const compose = (chain: number[], f: number): Mat3 => {
    const m = identity();
    for (const j of chain) multiply(m, jointRotation(bvh, j, f), m);
    if (basis && basisT) return multiply(multiply(basisT, m), basis);
    return m;
  };
  for (let f = 0; f < n; f++) {
    const head = matrixToEuler(compose(headChain, f), 'YXZ');
    const torso = matrixToEuler(compose(torsoChain, f), 'YXZ');
    src[0][f] = head.x;
    src[1][f] = head.y;
    src[2][f] = head.z;
    src[3][f] = torso.x;
    src[4][f] = torso.y;
    src[5][f] = torso.z;
  }
  return { fps, streams: resampleUniform(src, 0, bvh.frameTime, fps) };
}

export interface MotionToBvhOptions {
  /** Rotation channel order of the joints (default 'YXZ', the corpus order, so angles are written as is). */
  order?: EulerOrder;
  /** The shoulders and arms too (BVH_ARM_JOINTS), with these angles. */
  arms?: BvhArmTracks;
}

/** Shoulder and arm joints of the upper body, each as pitch, yaw, roll (degrees, Euler YXZ about the parent's axes). */
export const BVH_ARM_JOINTS = [
  ['leftShoulder', 'LeftShoulder', 'Spine', [5, 35, 0]],
  ['leftUpperArm', 'LeftArm', 'LeftShoulder', [15, -3, 0]],
  ['leftLowerArm', 'LeftForeArm', 'LeftArm', [5, -25, 3]],
  ['rightShoulder', 'RightShoulder', 'Spine', [-5, 35, 0]],
  ['rightUpperArm', 'RightArm', 'RightShoulder', [-15, -3, 0]],
  ['rightLowerArm', 'RightForeArm', 'RightArm', [-5, -25, 3]],
] as const;
export type BvhArmRole = (typeof BVH_ARM_JOINTS)[number][0];

/** Arm angle tracks (e.g. the page's shoulder rules) at `fps`: per role [pitch, yaw, roll] in degrees. */
export interface BvhArmTracks {
  fps: number;
  tracks: Partial<Record<BvhArmRole, readonly [ArrayLike<number>, ArrayLike<number>, ArrayLike<number>]>>;
}

/**
 * A small rig carrying a motion: Hips > Spine > Neck > Head (centimetres, Y up, facing +Z), and with
 * `options.arms` Spine > Left/RightShoulder > Arm > ForeArm (our character's proportions). Spine holds
 * the torso rotation, Head the head rotation, the arm joints their tracks; Hips and Neck stay at rest
 * (the motion has no pelvis or neck of its own). bvhToMotion reads it back (mapping 'laughmotion').
 */
export function motionToBvh(motion: Motion, options: MotionToBvhOptions = {}): Bvh {
  const order = options.order ?? 'YXZ';
  const rot = order.split('').map((a) => `${a}rotation` as BvhChannel);
  const joints: BvhJoint[] = [
    {
      name: 'Hips',
      parent: -1,
      offset: [0, 95, 0],
      channels: ['Xposition', 'Yposition', 'Zposition', ...rot],
      channelStart: 0,
      endSite: null,
    },
    { name: 'Spine', parent: 0, offset: [0, 10, 0], channels: rot, channelStart: 6, endSite: null },
    { name: 'Neck', parent: 1, offset: [0, 45, 0], channels: rot, channelStart: 9, endSite: null },
    { name: 'Head', parent: 2, offset: [0, 10, 0], channels: rot, channelStart: 12, endSite: [0, 18, 0] },
  ];
  const arms = options.arms;
  const armRows: [number, readonly [ArrayLike<number>, ArrayLike<number>, ArrayLike<number>]][] = [];
  if (arms)
    for (const [role, name, parent, offset] of BVH_ARM_JOINTS) {
      const last = role.endsWith('LowerArm');
      joints.push({
        name,
        parent: joints.findIndex((j) => j.name === parent),
        offset: [...offset],
        channels: rot,
        channelStart: 15 + 3 * armRows.length,
        // The hand: from the elbow to the wrist resting on the belly.
        endSite: last ? [role.startsWith('left') ? -12 : 12, -10, 13] : null,
      });
      armRows.push([15 + 3 * armRows.length, arms.tracks[role] ?? [[], [], []]]);
    }
  const channelCount = 15 + 3 * armRows.length;
  const n = motion.streams[0]?.length ?? 0;
  const data = new Float64Array(n * channelCount);
  /** An arm track at motion frame f (linear between its frames, held at its ends, 0 if empty). */
  const armAt = (a: ArrayLike<number>, f: number): number => {
    if (a.length === 0 || !arms) return 0;
    const x = Math.min(Math.max((f / motion.fps) * arms.fps, 0), a.length - 1);
    const k = Math.floor(x);
    return k + 1 < a.length ? a[k] + (a[k + 1] - a[k]) * (x - k) : a[k];
  };
  const s = motion.streams;
  const anglesIn = (x: number, y: number, z: number): number[] => {
    if (order === 'YXZ') return [y, x, z];
    const e = matrixToEuler(eulerToMatrix({ x, y, z }, 'YXZ'), order);
    return order.split('').map((a) => (a === 'X' ? e.x : a === 'Y' ? e.y : e.z));
  };
  for (let f = 0; f < n; f++) {
    const row = f * channelCount;
    data[row + 1] = 95; // Hips position = its offset
    data.set(anglesIn(s[3][f], s[4][f], s[5][f]), row + 6);
    data.set(anglesIn(s[0][f], s[1][f], s[2][f]), row + 12);
    for (const [start, [p, y, r]] of armRows)
      data.set(anglesIn(armAt(p, f), armAt(y, f), armAt(r, f)), row + start);
  }
  return { joints, frameTime: 1 / motion.fps, frameCount: n, channelCount, data };
}

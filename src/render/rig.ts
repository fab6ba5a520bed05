import * as THREE from 'three';
import { FACE_SHAPES, type FaceShape } from '../face/face-shapes.ts';
import { ARM_ROLES } from './shoulder-rules.ts';

/**
 * Where the laugh goes on an avatar: the bones that carry each motion role, with their rest pose,
 * and the meshes (or VRM expressions) that carry the face. Built from our character, any glTF
 * humanoid (VRM humanoid or Mixamo-style names, or an explicit mapping) or a VRM.
 */
export const ROLES = ['torso', 'head', ...ARM_ROLES] as const;
export type Role = (typeof ROLES)[number];

export interface RigBone {
  bone: THREE.Object3D;
  /** Track-name node id: the sanitized name when unique under the root, else the uuid. */
  nodeId: string;
  /** Local rest rotation. */
  rest: THREE.Quaternion;
  /** The parent's rest rotation in the rig root's frame (rest-pose awareness, see clip.ts). */
  parentRest: THREE.Quaternion;
}

export interface FaceBinding {
  /** e.g. 'face.morphTargetInfluences[jawOpen]' or 'VRMExpression_aa.weight' */
  track: string;
  shape: FaceShape;
  /** Gain applied to the face weight. */
  gain: number;
  /** The target is the shape's in-between corrective: it gets inbetweenWeight(w), not w. */
  inbetween?: boolean;
}

/**
 * In-between correctives. A morph target moves vertices on straight lines, so a lid that sweeps
 * over the eyeball cuts into it half-way (the iris shows through a half-closed lid). A target
 * named `<shape>_inbetween` holds the offset from the straight path to the true sweep at w = 1/2;
 * weighted by 4 w (1 - w) it is full at w = 1/2 and zero at 0 and 1.
 */
export const INBETWEEN_SUFFIX = '_inbetween';
export const inbetweenWeight = (w: number): number => 4 * w * (1 - w);

export interface Rig {
  root: THREE.Object3D;
  bones: Partial<Record<Role, RigBone>>;
  face: FaceBinding[];
}

/** Candidate bone names per role, compared after normalization (see normalizeBoneName). */
export const DEFAULT_BONE_CANDIDATES: Record<Role, string[]> = {
  torso: ['spine', 'abdomen', 'spine1', 'spine01', 'lowerback', 'waist', 'torso', 'chest'],
  head: ['head'],
  leftShoulder: ['leftshoulder', 'shoulderl', 'lshoulder', 'claviclel', 'leftclavicle', 'lclavicle'],
  rightShoulder: ['rightshoulder', 'shoulderr', 'rshoulder', 'clavicler', 'rightclavicle', 'rclavicle'],
  // Mixamo LeftArm/LeftForeArm, Rigify upper_arm.L/forearm.L, CC lupperarm/lforearm, RobotExpressive UpperArmL.
  leftUpperArm: ['leftupperarm', 'upperarml', 'leftarm', 'lupperarm', 'leftuparm'],
  rightUpperArm: ['rightupperarm', 'upperarmr', 'rightarm', 'rupperarm', 'rightuparm'],
  leftLowerArm: ['leftlowerarm', 'lowerarml', 'leftforearm', 'forearml', 'lforearm', 'llowerarm'],
  rightLowerArm: ['rightlowerarm', 'lowerarmr', 'rightforearm', 'forearmr', 'rforearm', 'rlowerarm'],
};

/** Lower case, separators dropped, common rig prefixes dropped: 'mixamorig:LeftShoulder' -> 'leftshoulder'. */
export function normalizeBoneName(name: string): string {
  let n = name.toLowerCase();
  // VRM 0 / VRoid joints: J_Bip_L_UpperArm -> leftupperarm.
  n = n.replace(/^j_bip_([lrc])_/, (_, side: string) =>
    side === 'l' ? 'left' : side === 'r' ? 'right' : '',
  );
  n = n.replace(/^(mixamorig\d*|armature|bip0*1|cc_base)[:_\-. |]*/, '');
  n = n.replace(/^(def|org)[-_.]/, '');
  return n.replace(/[^a-z0-9]/g, '');
}

export interface RigOptions {
  /** Role -> exact bone (node) name, overriding the name search. */
  mapping?: Partial<Record<Role, string>>;
  /** Face shape -> morph target name on the avatar (default: the ARKit name itself). */
  faceMapping?: Partial<Record<FaceShape, string>>;
}

const sanitize = (name: string): string => THREE.PropertyBinding.sanitizeNodeName(name);

/** The node's id in track names under `root`: its name when unique there and track-safe, else its uuid. */
export function nodeIdOf(root: THREE.Object3D, node: THREE.Object3D): string {
  if (!node.name || sanitize(node.name) !== node.name) return node.uuid;
  let count = 0;
  root.traverse((o) => {
    if (o.name === node.name) count++;
  });
  return count === 1 ? node.name : node.uuid;
}

function rigBone(root: THREE.Object3D, bone: THREE.Object3D): RigBone {
  root.updateMatrixWorld(true);
  const rootInv = root.matrixWorld.clone().invert();
  const parentRest = new THREE.Quaternion();
  if (bone.parent) {
    const m = rootInv.clone().multiply(bone.parent.matrixWorld);
    const pos = new THREE.Vector3();
    const scl = new THREE.Vector3();
    m.decompose(pos, parentRest, scl);
  }
  return { bone, nodeId: nodeIdOf(root, bone), rest: bone.quaternion.clone(), parentRest };
}

/** Finds the motion bones and face targets of any humanoid under `root` (call in rest pose). */
export function rigFromObject(root: THREE.Object3D, options: RigOptions = {}): Rig {
  const all: THREE.Object3D[] = [];
  root.traverse((o) => {
    if ((o as THREE.Bone).isBone) all.push(o);
  });
  // Some exporters keep skeleton joints as plain nodes: fall back to every node.
  if (all.length === 0) root.traverse((o) => all.push(o));
  const bones: Partial<Record<Role, RigBone>> = {};
  for (const role of ROLES) {
    let found: THREE.Object3D | undefined;
    const exact = options.mapping?.[role];
    if (exact) {
      found = root.getObjectByName(exact) ?? root.getObjectByName(sanitize(exact));
      if (!found) throw new Error(`retarget: no node named "${exact}" for role ${role}`);
    } else {
      for (const cand of DEFAULT_BONE_CANDIDATES[role]) {
        found = all.find((o) => normalizeBoneName(o.name) === cand);
        if (found) break;
      }
    }
    if (found) bones[role] = rigBone(root, found);
  }
  const face: FaceBinding[] = [];
  root.traverse((o) => {
    const mesh = o as THREE.Mesh;
    if (!mesh.isMesh || !mesh.morphTargetDictionary) return;
    for (const shape of FACE_SHAPES) {
      const target = options.faceMapping?.[shape] ?? shape;
      if (mesh.morphTargetDictionary[target] === undefined) continue;
      face.push({ track: `${nodeIdOf(root, mesh)}.morphTargetInfluences[${target}]`, shape, gain: 1 });
      const mid = `${target}${INBETWEEN_SUFFIX}`;
      if (mesh.morphTargetDictionary[mid] !== undefined)
        face.push({
          track: `${nodeIdOf(root, mesh)}.morphTargetInfluences[${mid}]`,
          shape,
          gain: 1,
          inbetween: true,
        });
    }
  });
  return { root, bones, face };
}

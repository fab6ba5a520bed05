import * as THREE from 'three';
import { FACE_SHAPES, type FaceShape } from '../face/face-shapes.ts';
import {
  type BodyFrame,
  bodyFrame,
  type FacingCue,
  faceHeadForward,
  facingYaw,
  relaxArms,
  standQuaternion,
} from './avatar-pose.ts';
import { normalizeBoneName, nodeIdOf, type Rig, type RigOptions, type Role, rigFromObject } from './rig.ts';

/**
 * A user's avatar made ready to laugh, shared by the demo and laughmotion/three: its rig (bones by
 * name, VRM humanoid or a mapping; the face from ARKit morphs, VRM expressions or other common
 * expression names), and, for showing it, a stand that turns it to face the camera, scales it and
 * puts it on the floor in a relaxed rest pose.
 */
export interface VrmLike {
  scene: THREE.Object3D;
  humanoid: { getNormalizedBoneNode(name: VrmBoneName): THREE.Object3D | null };
  expressionManager?: { getExpressionTrackName(name: string): string | null } | null;
  update(delta: number): void;
}

/** Each motion role's VRM humanoid bone. */
export const VRM_ROLE_BONES = {
  torso: 'spine',
  head: 'head',
  leftShoulder: 'leftShoulder',
  rightShoulder: 'rightShoulder',
  leftUpperArm: 'leftUpperArm',
  rightUpperArm: 'rightUpperArm',
  leftLowerArm: 'leftLowerArm',
  rightLowerArm: 'rightLowerArm',
} as const satisfies Record<Role, string>;
export type VrmBoneName = (typeof VRM_ROLE_BONES)[Role];

/** VRM expressions standing in for our ARKit face shapes, with their gains (the first one found is used). */
export const VRM_EXPRESSIONS: [FaceShape, string[], number][] = [
  ['jawOpen', ['aa'], 0.8],
  ['mouthSmileLeft', ['happy'], 1],
  ['eyeBlinkLeft', ['blinkLeft', 'blink'], 1],
  ['eyeBlinkRight', ['blinkRight'], 1],
];

/**
 * Morph-target names (normalized as bone names are) other rigs use for our shapes: VRM presets as
 * morphs, VRoid `Fcl_*`, VRChat visemes, plain names. A shape with its ARKit name on the mesh, or a
 * `faceMapping` entry, does not look here. One target drives one shape (a single `blink` drives the
 * left lid track only, so two tracks never write the same influence).
 */
export const EXPRESSION_ALIASES: [FaceShape, string[], number][] = [
  ['jawOpen', ['mouthopen', 'aa', 'a', 'moutha', 'fclmtha', 'vrcvaa', 'visemeaa', 'jawdrop'], 0.8],
  [
    'mouthSmileLeft',
    ['mouthsmilel', 'smileleft', 'smilel', 'happy', 'joy', 'smile', 'fclalljoy', 'fclmthjoy'],
    1,
  ],
  ['mouthSmileRight', ['mouthsmiler', 'smileright', 'smiler'], 1],
  ['eyeBlinkLeft', ['eyeblinkl', 'blinkleft', 'blinkl', 'fcleyeclosel', 'blink', 'fcleyeclose'], 1],
  ['eyeBlinkRight', ['eyeblinkr', 'blinkright', 'blinkr', 'fcleyecloser'], 1],
  ['eyeSquintLeft', ['eyesquintl', 'squintleft', 'squint'], 1],
  ['eyeSquintRight', ['eyesquintr', 'squintright'], 1],
  ['cheekSquintLeft', ['cheeksquintl', 'cheekraise', 'cheekraisel', 'cheeksquint'], 1],
  ['cheekSquintRight', ['cheeksquintr', 'cheekraiser'], 1],
  ['browInnerUp', ['browup', 'browsup', 'browraise', 'browinnerupl'], 1],
];

export interface AvatarRigOptions extends RigOptions {
  vrm?: VrmLike | null;
}

/** Bones and face of an avatar under `root` (in its rest pose). */
export function avatarRig(root: THREE.Object3D, options: AvatarRigOptions = {}): Rig {
  const { vrm, ...rigOptions } = options;
  const mapping: Partial<Record<Role, string>> = {};
  if (vrm)
    for (const [role, bone] of Object.entries(VRM_ROLE_BONES) as [Role, VrmBoneName][]) {
      const node = vrm.humanoid.getNormalizedBoneNode(bone);
      if (node) mapping[role] = node.name;
    }
  const rig = rigFromObject(root, { ...rigOptions, mapping: { ...mapping, ...rigOptions.mapping } });
  const bound = new Set(rig.face.map((f) => f.shape));
  const em = vrm?.expressionManager;
  if (em)
    for (const [shape, names, gain] of VRM_EXPRESSIONS) {
      if (bound.has(shape)) continue;
      for (const name of names) {
        const track = em.getExpressionTrackName(name);
        if (!track) continue;
        rig.face.push({ track, shape, gain });
        bound.add(shape);
        break;
      }
    }
  bindAliases(root, rig, bound, rigOptions.faceMapping ?? {});
  return rig;
}

function morphMeshes(root: THREE.Object3D): THREE.Mesh[] {
  const out: THREE.Mesh[] = [];
  root.traverse((o) => {
    const m = o as THREE.Mesh;
    if (m.isMesh && m.morphTargetDictionary && Object.keys(m.morphTargetDictionary).length > 0) out.push(m);
  });
  return out;
}

function bindAliases(
  root: THREE.Object3D,
  rig: Rig,
  bound: Set<FaceShape>,
  faceMapping: Partial<Record<FaceShape, string>>,
): void {
  const meshes = morphMeshes(root);
  const used = new Set<string>();
  for (const f of rig.face) used.add(targetOf(f.track));
  for (const [shape, aliases, gain] of EXPRESSION_ALIASES) {
    if (bound.has(shape) || faceMapping[shape]) continue;
    for (const alias of aliases) {
      let hit: string | undefined;
      for (const mesh of meshes)
        for (const key of Object.keys(mesh.morphTargetDictionary!)) {
          if (used.has(key) || normalizeBoneName(key) !== alias) continue;
          hit = key;
          rig.face.push({ track: `${nodeIdOf(root, mesh)}.morphTargetInfluences[${key}]`, shape, gain });
        }
      if (hit) {
        used.add(hit);
        bound.add(shape);
        break;
      }
    }
  }
}

/** 'face.morphTargetInfluences[jawOpen]' -> 'jawOpen'; 'VRMExpression_aa.weight' -> 'VRMExpression_aa'. */
function targetOf(track: string): string {
  const m = /\[([^\]]+)\]$/.exec(track);
  return m ? m[1] : track.replace(/\.weight$/, '');
}

export interface FaceReport {
  /** 'jawOpen <- Surprised' per shape driven. */
  driven: string[];
  /** The avatar's own expressions (morph targets, VRM expressions) nothing drives. */
  unused: string[];
}

/** Which of the avatar's expressions the laugh drives, and which it leaves alone. */
export function faceReport(root: THREE.Object3D, rig: Rig, vrmExpressions: string[] = []): FaceReport {
  const driven = new Map<FaceShape, string>();
  const usedTargets = new Set<string>();
  for (const f of rig.face) {
    if (f.inbetween) continue;
    const t = targetOf(f.track).replace(/^VRMExpression_/, '');
    usedTargets.add(t);
    if (!driven.has(f.shape)) driven.set(f.shape, t);
  }
  const all = new Set<string>(vrmExpressions);
  for (const m of morphMeshes(root)) for (const k of Object.keys(m.morphTargetDictionary!)) all.add(k);
  return {
    driven: FACE_SHAPES.filter((s) => driven.has(s)).map((s) =>
      driven.get(s) === s ? s : `${s} <- ${driven.get(s)}`,
    ),
    unused: [...all].filter((k) => !usedTargets.has(k) && !k.endsWith('_inbetween')),
  };
}

export interface StandOptions extends AvatarRigOptions {
  /** Height (m) the avatar is scaled to (default 1.75). */
  height?: number;
  /** Lower T/A-pose arms and turn a head resting backwards before the laugh (default true). */
  relax?: boolean;
}

/**
 * An avatar on our stage: `root` (which the stage turns and places) holds a stand that turns the
 * model to face +Z (detected from its rest pose, or set with `setYaw`), scales it and puts it on the
 * floor. `rig` binds under `root`, so the laugh's angles are about the avatar's own axes.
 */
export class StandingAvatar {
  readonly root = new THREE.Group();
  private readonly stand = new THREE.Group();
  rig: Rig;
  readonly frame: BodyFrame;
  /** The turn (radians about +Y) that faces the model to the camera, from `frame`. */
  readonly detectedYaw: number;
  yaw: number;
  /** Degrees the head was turned to face where the body faces (0: it already did). */
  readonly headTurn: number;
  /** Arms lowered from a T/A-pose. */
  readonly relaxed: ('left' | 'right')[];

  constructor(
    readonly model: THREE.Object3D,
    private readonly options: StandOptions = {},
  ) {
    model.updateMatrixWorld(true);
    const found = avatarRig(model, options);
    this.frame = bodyFrame(model, found);
    const relax = options.relax ?? true;
    this.headTurn = relax ? faceHeadForward(found, this.frame) : 0;
    this.relaxed = relax ? relaxArms(found, this.frame) : [];
    this.detectedYaw = facingYaw(this.frame);
    this.yaw = this.detectedYaw;
    this.root.add(this.stand);
    this.stand.add(model);
    this.rig = this.place();
  }

  get cue(): FacingCue {
    return this.frame.cue;
  }

  /** Turns the model (radians about +Y from as loaded; 'auto' = detected); rebuilds `rig`. */
  setYaw(yaw: number | 'auto'): Rig {
    for (const rb of Object.values(this.rig.bones)) rb?.bone.quaternion.copy(rb.rest);
    this.yaw = yaw === 'auto' ? this.detectedYaw : yaw;
    this.rig = this.place();
    return this.rig;
  }

  private place(): Rig {
    const saved = { p: this.root.position.clone(), q: this.root.quaternion.clone() };
    this.root.position.set(0, 0, 0);
    this.root.quaternion.identity();
    const s = this.stand;
    s.quaternion.copy(standQuaternion(this.frame, this.yaw));
    s.scale.setScalar(1);
    s.position.set(0, 0, 0);
    this.root.updateMatrixWorld(true);
    let box = extent(this.model);
    s.scale.setScalar((this.options.height ?? 1.75) / Math.max(1e-6, box.max.y - box.min.y));
    this.root.updateMatrixWorld(true);
    box = extent(this.model);
    s.position.y = -box.min.y;
    // Centred under the head, so the stage's framing and side-by-side gap fit it like our figure.
    const head = avatarRig(this.model, this.options).bones.head?.bone;
    if (head) {
      const p = head.getWorldPosition(new THREE.Vector3());
      s.position.x = -p.x;
      s.position.z = -p.z;
    }
    this.root.updateMatrixWorld(true);
    const rig = avatarRig(this.root, this.options);
    this.root.position.copy(saved.p);
    this.root.quaternion.copy(saved.q);
    this.root.updateMatrixWorld(true);
    return rig;
  }
}

/** The model's bounds: its meshes, or its joints when it has no mesh. */
function extent(model: THREE.Object3D): THREE.Box3 {
  const box = new THREE.Box3().setFromObject(model);
  if (box.isEmpty()) model.traverse((o) => box.expandByPoint(o.getWorldPosition(new THREE.Vector3())));
  return box;
}

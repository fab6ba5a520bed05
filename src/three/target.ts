/**
 * Where a laugh plays: any three.js object with a humanoid skeleton (our own character, a glTF/GLB
 * humanoid, a VRM), its rig (src/render/rig.ts) and one AnimationMixer the user may share with
 * their own clips.
 */
import * as THREE from 'three';
import { avatarRig, type VrmLike } from '../render/avatar.ts';
import { bodyFrame, type FacingCue, faceHeadForward, facingYaw, relaxArms } from '../render/avatar-pose.ts';
import type { Rig, RigOptions } from '../render/rig.ts';

export type { VrmLike } from '../render/avatar.ts';

/** A loaded glTF ({ scene, userData }), e.g. from GLTFLoader.loadAsync. */
export interface GltfLike {
  scene: THREE.Object3D;
  userData?: Record<string, unknown>;
}

export type AttachSource = THREE.Object3D | GltfLike | VrmLike;

export interface AttachOptions extends RigOptions {
  /**
   * Put the avatar in a relaxed rest pose first (arms down from a T/A-pose, a backwards-resting head
   * turned to face forward; src/render/avatar-pose.ts) and report its facing. Default false: the
   * object is used as it stands.
   */
  relax?: boolean;
}

export interface TargetFacing {
  yaw: number;
  cue: FacingCue;
  /** Degrees the head was turned to face where the body faces. */
  headTurn: number;
}

export interface LaughTarget {
  /** The object the clips bind to (the mixer's root). */
  root: THREE.Object3D;
  rig: Rig;
  mixer: THREE.AnimationMixer;
  /** The VRM behind it, if any. */
  vrm: VrmLike | null;
  /** With `relax`: the turn about +Y (radians) that would face it to +Z, and what it was read from. */
  facing: TargetFacing | null;
  /** Advances the mixer (and the VRM's expressions and springs): call once per frame. */
  update(delta: number): void;
}

const isVrm = (s: AttachSource): s is VrmLike =>
  typeof (s as VrmLike).humanoid?.getNormalizedBoneNode === 'function' && (s as VrmLike).scene !== undefined;
const isObject3D = (s: AttachSource): s is THREE.Object3D => (s as THREE.Object3D).isObject3D === true;

/**
 * Finds the torso, head and shoulder bones and the face (ARKit-named morph targets, or VRM
 * expressions) of `source`, which must be in its rest pose. A glTF whose userData holds a VRM
 * (GLTFLoader with three-vrm's VRMLoaderPlugin) is treated as that VRM.
 */
export function attach(source: AttachSource, options: AttachOptions = {}): LaughTarget {
  let vrm: VrmLike | null = null;
  if (isVrm(source)) vrm = source;
  else if (!isObject3D(source) && source.userData?.vrm && isVrm(source.userData.vrm as AttachSource))
    vrm = source.userData.vrm as VrmLike;
  const root = vrm ? vrm.scene : isObject3D(source) ? source : source.scene;
  let facing: TargetFacing | null = null;
  if (options.relax) {
    // Lower T/A-pose arms and turn a backwards-resting head before the rest pose is recorded.
    const found = avatarRig(root, { ...options, vrm });
    const frame = bodyFrame(root, found);
    const headTurn = faceHeadForward(found, frame);
    relaxArms(found, frame);
    facing = { yaw: facingYaw(frame), cue: frame.cue, headTurn };
  }
  const rig = avatarRig(root, { ...options, vrm });
  if (!rig.bones.head && !rig.bones.torso)
    throw new Error(
      `${root.name || 'object'}: no head or spine bone found (give a mapping, e.g. { mapping: { head: 'Bone_12' } })`,
    );
  const mixer = new THREE.AnimationMixer(root);
  const v = vrm;
  return {
    root,
    rig,
    mixer,
    vrm,
    facing,
    update(delta: number): void {
      mixer.update(delta);
      v?.update(delta);
    },
  };
}

/**
 * Loads a glTF/GLB/VRM file and attaches to it. For VRM pass a GLTFLoader with three-vrm's plugin
 * registered (`loader.register((p) => new VRMLoaderPlugin(p))`); three-vrm stays optional.
 */
export async function loadAvatar(
  url: string | URL,
  options: AttachOptions & { loader?: { loadAsync(url: string): Promise<GltfLike> } } = {},
): Promise<LaughTarget> {
  let loader = options.loader;
  if (!loader) {
    const { GLTFLoader } = await import('three/examples/jsm/loaders/GLTFLoader.js');
    loader = new GLTFLoader();
  }
  const gltf = await loader.loadAsync(String(url));
  return attach(gltf, options);
}

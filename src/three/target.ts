/**
 * Where a laugh plays: any three.js object with a humanoid skeleton (our own character, a glTF/GLB
 * humanoid, a VRM), its rig (src/render/rig.ts) and one AnimationMixer the user may share with
 * their own clips.
 */
import * as THREE from 'three';
import type { FaceShape } from '../face/face-shapes.ts';
import { type Rig, type RigOptions, type Role, rigFromObject } from '../render/rig.ts';

/** What laughmotion uses of a VRM (@pixiv/three-vrm's VRM satisfies it; no import needed). */
export interface VrmLike {
  scene: THREE.Object3D;
  humanoid: {
    getNormalizedBoneNode(name: 'spine' | 'head' | 'leftShoulder' | 'rightShoulder'): THREE.Object3D | null;
  };
  expressionManager?: { getExpressionTrackName(name: string): string | null } | null;
  update(delta: number): void;
}

/** A loaded glTF ({ scene, userData }), e.g. from GLTFLoader.loadAsync. */
export interface GltfLike {
  scene: THREE.Object3D;
  userData?: Record<string, unknown>;
}

export type AttachSource = THREE.Object3D | GltfLike | VrmLike;

export interface LaughTarget {
  /** The object the clips bind to (the mixer's root). */
  root: THREE.Object3D;
  rig: Rig;
  mixer: THREE.AnimationMixer;
  /** The VRM behind it, if any. */
  vrm: VrmLike | null;
  /** Advances the mixer (and the VRM's expressions and springs): call once per frame. */
  update(delta: number): void;
}

const isVrm = (s: AttachSource): s is VrmLike =>
  typeof (s as VrmLike).humanoid?.getNormalizedBoneNode === 'function' && (s as VrmLike).scene !== undefined;
const isObject3D = (s: AttachSource): s is THREE.Object3D => (s as THREE.Object3D).isObject3D === true;

/** VRM expressions standing in for our ARKit face shapes, with their gains. */
const VRM_FACE: [FaceShape, string, number][] = [
  ['jawOpen', 'aa', 0.8],
  ['mouthSmileLeft', 'happy', 1],
  ['eyeBlinkLeft', 'blinkLeft', 1],
  ['eyeBlinkRight', 'blinkRight', 1],
];

/**
 * Finds the torso, head and shoulder bones and the face (ARKit-named morph targets, or VRM
 * expressions) of `source`, which must be in its rest pose. A glTF whose userData holds a VRM
 * (GLTFLoader with three-vrm's VRMLoaderPlugin) is treated as that VRM.
 */
export function attach(source: AttachSource, options: RigOptions = {}): LaughTarget {
  let vrm: VrmLike | null = null;
  if (isVrm(source)) vrm = source;
  else if (!isObject3D(source) && source.userData?.vrm && isVrm(source.userData.vrm as AttachSource))
    vrm = source.userData.vrm as VrmLike;
  const root = vrm ? vrm.scene : isObject3D(source) ? source : source.scene;
  let rig: Rig;
  if (vrm) {
    const names: Partial<Record<Role, string>> = {};
    for (const [role, bone] of [
      ['torso', 'spine'],
      ['head', 'head'],
      ['leftShoulder', 'leftShoulder'],
      ['rightShoulder', 'rightShoulder'],
    ] as const) {
      const node = vrm.humanoid.getNormalizedBoneNode(bone);
      if (node) names[role] = node.name;
    }
    rig = rigFromObject(root, { ...options, mapping: { ...names, ...options.mapping } });
    const em = vrm.expressionManager;
    if (em)
      for (const [shape, expression, gain] of VRM_FACE) {
        const track = em.getExpressionTrackName(expression);
        if (track) rig.face.push({ track, shape, gain });
      }
  } else rig = rigFromObject(root, options);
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
  options: RigOptions & { loader?: { loadAsync(url: string): Promise<GltfLike> } } = {},
): Promise<LaughTarget> {
  let loader = options.loader;
  if (!loader) {
    const { GLTFLoader } = await import('three/examples/jsm/loaders/GLTFLoader.js');
    loader = new GLTFLoader();
  }
  const gltf = await loader.loadAsync(String(url));
  return attach(gltf, options);
}

import * as THREE from 'three';
import { buildBodyGeometry } from './body-geometry.ts';
import { type Palette, PALETTES } from './character-palettes.ts';
import { BONE_NAMES, BONE_PARENT, BONE_POS, type BoneName } from './character-skeleton.ts';
import { buildHeadGeometry } from './head-geometry.ts';

export { type Palette, PALETTES } from './character-palettes.ts';
export { BONE_NAMES, type BoneName } from './character-skeleton.ts';

/**
 * laughmotion's own character, built in code: a stylized upper-body-forward figure with a
 * SkinnedMesh body and a SkinnedMesh head that carries the ARKit-named face morph targets.
 * Bones use VRM humanoid names, so the same retargeting path serves our character and user avatars.
 * Faces +Z, Y up (the corpus convention, src/core/streams.ts); metres.
 */
export interface Character {
  root: THREE.Group;
  bones: Record<BoneName, THREE.Bone>;
  skeleton: THREE.Skeleton;
  body: THREE.SkinnedMesh;
  /** The moving face features (lids, brows, mouth, cheeks); its morph targets are FACE_SHAPES. */
  face: THREE.SkinnedMesh;
  /** The rest of the head (skull, hair, ears, nose, eyes): no morph targets, so it skins cheaply. */
  head: THREE.SkinnedMesh;
}

export function buildCharacter(palette: Palette = PALETTES.teal): Character {
  const col = (hex: number): THREE.Color => new THREE.Color(hex);
  const root = new THREE.Group();
  root.name = 'laughmotion-character';

  // Skeleton in bind pose (world = local offsets from parents; no rest rotations).
  const bones = {} as Record<BoneName, THREE.Bone>;
  for (const name of BONE_NAMES) {
    const b = new THREE.Bone();
    b.name = name;
    bones[name] = b;
  }
  for (const name of BONE_NAMES) {
    const parent = BONE_PARENT[name];
    const p = new THREE.Vector3(...BONE_POS[name]);
    if (parent) {
      p.sub(new THREE.Vector3(...BONE_POS[parent]));
      bones[parent].add(bones[name]);
    } else root.add(bones[name]);
    bones[name].position.copy(p);
  }
  root.updateMatrixWorld(true);
  const skeleton = new THREE.Skeleton(BONE_NAMES.map((n) => bones[n]));

  const body = new THREE.SkinnedMesh(buildBodyGeometry(palette, col), materials());
  body.name = 'body';
  const headParts = buildHeadGeometry(palette, col);
  const face = new THREE.SkinnedMesh(headParts.features, materials());
  face.name = 'face';
  const head = new THREE.SkinnedMesh(headParts.head, materials());
  head.name = 'head-mesh';
  for (const m of [body, head, face]) {
    m.castShadow = true;
    m.receiveShadow = true;
    m.frustumCulled = false;
    root.add(m);
    m.bind(skeleton);
  }
  return { root, bones, skeleton, body, face, head };
}

function materials(): THREE.Material[] {
  return [
    new THREE.MeshStandardMaterial({ vertexColors: true, roughness: 0.72, metalness: 0 }),
    new THREE.MeshStandardMaterial({ vertexColors: true, roughness: 0.18, metalness: 0 }),
  ];
}

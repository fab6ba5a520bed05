/**
 * A humanoid the e2e test builds itself: Mixamo-style bone names, rest rotations unlike ours, a
 * skinned box body, exported to GLB with three's GLTFExporter (in Node, with a minimal FileReader).
 */
import * as THREE from 'three';
import { GLTFExporter } from 'three/examples/jsm/exporters/GLTFExporter.js';
import { installNodeFileReader } from '../render/node-file-reader.ts';
import { restBone } from '../render/rest-bone.ts';

export async function testAvatarGlb(): Promise<Buffer> {
  installNodeFileReader();
  const scene = new THREE.Scene();
  const armature = new THREE.Group();
  armature.name = 'Armature';
  scene.add(armature);
  // Rest rotations chosen so local axes point anywhere; positions are in each parent's frame.
  const hips = restBone('mixamorigHips', [0, 1, 0], [0, 0, 0]);
  const spine = restBone('mixamorigSpine', [0, 0.1, 0], [0.4, -0.7, 0.3]);
  const neck = restBone('mixamorigNeck', [0, 0, 0], [-0.9, 0.2, 1.1]);
  const head = restBone('mixamorigHead', [0, 0, 0], [1.3, 0.5, -0.4]);
  armature.add(hips);
  hips.add(spine);
  spine.add(neck);
  neck.add(head);
  scene.updateMatrixWorld(true);
  // Place neck and head at world heights 1.45 / 1.55 whatever the rotated parent frames.
  const placeAt = (b: THREE.Bone, world: THREE.Vector3) => {
    b.parent!.updateMatrixWorld(true);
    b.position.copy(b.parent!.worldToLocal(world.clone()));
    b.updateMatrixWorld(true);
  };
  placeAt(neck, new THREE.Vector3(0, 1.45, 0));
  placeAt(head, new THREE.Vector3(0, 1.55, 0));
  const bones = [hips, spine, neck, head];
  // Body: a torso box (spine) and a head box (head), rigidly skinned.
  const torso = new THREE.BoxGeometry(0.36, 0.5, 0.22).translate(0, 1.25, 0);
  const headBox = new THREE.BoxGeometry(0.24, 0.26, 0.24).translate(0, 1.7, 0);
  const legs = new THREE.BoxGeometry(0.3, 0.95, 0.2).translate(0, 0.5, 0);
  const parts: [THREE.BufferGeometry, number][] = [
    [torso, 1],
    [headBox, 3],
    [legs, 0],
  ];
  const geos = parts.map(([g, bone]) => {
    const n = g.getAttribute('position').count;
    g.setAttribute(
      'skinIndex',
      new THREE.Uint16BufferAttribute(
        new Uint16Array(n * 4).map((_, i) => (i % 4 === 0 ? bone : 0)),
        4,
      ),
    );
    g.setAttribute(
      'skinWeight',
      new THREE.Float32BufferAttribute(
        new Float32Array(n * 4).map((_, i) => (i % 4 === 0 ? 1 : 0)),
        4,
      ),
    );
    return g.toNonIndexed();
  });
  const colors = [0xd94f3d, 0xf2c6a0, 0x2f4b7c];
  geos.forEach((g, i) => {
    const mesh = new THREE.SkinnedMesh(g, new THREE.MeshStandardMaterial({ color: colors[i] }));
    mesh.name = `part${i}`;
    armature.add(mesh);
    mesh.bind(new THREE.Skeleton(bones));
  });
  const glb = (await new GLTFExporter().parseAsync(scene, { binary: true })) as ArrayBuffer;
  return Buffer.from(glb);
}

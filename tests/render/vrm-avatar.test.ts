import * as THREE from 'three';
import { GLTFExporter } from 'three/examples/jsm/exporters/GLTFExporter.js';
import { describe, expect, it } from 'vitest';
import type { Motion } from '../../src/core/types.ts';
import { FACE_SHAPES, type FaceTrack } from '../../src/face/face-shapes.ts';
import { loadAvatar } from '../../src/app/scene-view.ts';
import { buildLaughClip } from '../../src/render/clip.ts';
import { installNodeFileReader } from './node-file-reader.ts';

/**
 * A VRM 1.0 avatar the test builds: a humanoid skeleton exported by GLTFExporter, then the
 * VRMC_vrm extension (humanoid bones, an 'aa' expression bound to a morph target) written into
 * the GLB's JSON chunk by hand. Loaded through the page's loader (three-vrm), retargeted, played.
 */

const BONES: [string, string | null, [number, number, number]][] = [
  ['hips', null, [0, 1, 0]],
  ['spine', 'hips', [0, 0.1, 0]],
  ['chest', 'spine', [0, 0.2, 0]],
  ['neck', 'chest', [0, 0.2, 0]],
  ['head', 'neck', [0, 0.1, 0]],
  ['leftUpperArm', 'chest', [0.2, 0.15, 0]],
  ['leftLowerArm', 'leftUpperArm', [0.25, 0, 0]],
  ['leftHand', 'leftLowerArm', [0.25, 0, 0]],
  ['rightUpperArm', 'chest', [-0.2, 0.15, 0]],
  ['rightLowerArm', 'rightUpperArm', [-0.25, 0, 0]],
  ['rightHand', 'rightLowerArm', [-0.25, 0, 0]],
  ['leftUpperLeg', 'hips', [0.1, -0.05, 0]],
  ['leftLowerLeg', 'leftUpperLeg', [0, -0.45, 0]],
  ['leftFoot', 'leftLowerLeg', [0, -0.45, 0]],
  ['rightUpperLeg', 'hips', [-0.1, -0.05, 0]],
  ['rightLowerLeg', 'rightUpperLeg', [0, -0.45, 0]],
  ['rightFoot', 'rightLowerLeg', [0, -0.45, 0]],
];

async function buildVrm(): Promise<ArrayBuffer> {
  installNodeFileReader();
  const scene = new THREE.Scene();
  const nodes = new Map<string, THREE.Bone>();
  for (const [name, parent, pos] of BONES) {
    const b = new THREE.Bone();
    b.name = `J_${name}`;
    b.position.set(...pos);
    nodes.set(name, b);
    (parent ? nodes.get(parent)! : scene).add(b);
  }
  // A face box on the head with one morph target (the mouth opening).
  const g = new THREE.BoxGeometry(0.2, 0.24, 0.2);
  const pos = g.getAttribute('position');
  const open = new Float32Array(pos.count * 3);
  for (let i = 0; i < pos.count; i++) if (pos.getY(i) < 0) open[i * 3 + 1] = -0.05;
  g.morphAttributes.position = [new THREE.BufferAttribute(open, 3)];
  const face = new THREE.Mesh(g, new THREE.MeshStandardMaterial());
  face.name = 'Face';
  face.position.set(0, 0.12, 0);
  nodes.get('head')!.add(face);
  const glb = (await new GLTFExporter().parseAsync(scene, { binary: true })) as ArrayBuffer;

  // Patch the JSON chunk: add VRMC_vrm.
  const dv = new DataView(glb);
  const jsonLen = dv.getUint32(12, true);
  const json = JSON.parse(new TextDecoder().decode(new Uint8Array(glb, 20, jsonLen)));
  const index = (name: string) => json.nodes.findIndex((n: { name?: string }) => n.name === name);
  const humanBones = Object.fromEntries(BONES.map(([n]) => [n, { node: index(`J_${n}`) }]));
  json.extensionsUsed = [...(json.extensionsUsed ?? []), 'VRMC_vrm'];
  json.extensions = {
    ...(json.extensions ?? {}),
    VRMC_vrm: {
      specVersion: '1.0',
      meta: {
        name: 'laughmotion test',
        version: '1',
        authors: ['laughmotion tests'],
        licenseUrl: 'https://vrm.dev/licenses/1.0/',
      },
      humanoid: { humanBones },
      expressions: { preset: { aa: { morphTargetBinds: [{ node: index('Face'), index: 0, weight: 1 }] } } },
    },
  };
  let text = JSON.stringify(json);
  while (text.length % 4) text += ' ';
  const jsonBytes = new TextEncoder().encode(text);
  const rest = new Uint8Array(glb, 20 + jsonLen);
  const out = new Uint8Array(12 + 8 + jsonBytes.length + rest.length);
  const odv = new DataView(out.buffer);
  odv.setUint32(0, 0x46546c67, true);
  odv.setUint32(4, 2, true);
  odv.setUint32(8, out.length, true);
  odv.setUint32(12, jsonBytes.length, true);
  odv.setUint32(16, 0x4e4f534a, true);
  out.set(jsonBytes, 20);
  out.set(rest, 20 + jsonBytes.length);
  return out.buffer;
}

describe('VRM avatars', () => {
  it('loads a VRM, drives its humanoid head/spine and its aa expression', async () => {
    const avatar = await loadAvatar(await buildVrm(), 'test.vrm');
    expect(avatar.update).toBeTypeOf('function');
    expect(avatar.rig.bones.head).toBeDefined();
    expect(avatar.rig.bones.torso).toBeDefined();
    // Arms through the humanoid map (this VRM has no shoulder bones: the arms still get their swing).
    expect(avatar.rig.bones.leftUpperArm?.bone.name).toBeTruthy();
    expect(avatar.rig.bones.rightLowerArm?.bone.name).toBeTruthy();
    expect(avatar.rig.face.map((f) => f.shape)).toContain('jawOpen');
    const n = 250;
    const streams = Array.from({ length: 6 }, (_, s) =>
      Float64Array.from(
        { length: n },
        (_, k) => (s === 0 ? 15 : s === 3 ? 8 : 0) * Math.sin((2 * Math.PI * k) / n),
      ),
    );
    const motion: Motion = { fps: 125, streams };
    const values = FACE_SHAPES.map((s) =>
      Float32Array.from({ length: 120 }, (_, k) => (s === 'jawOpen' ? k / 119 : 0)),
    );
    const face: FaceTrack = { fps: 60, names: FACE_SHAPES, values };
    const clip = buildLaughClip(motion, face, avatar.rig);
    const mixer = new THREE.AnimationMixer(avatar.root);
    mixer.clipAction(clip).play();
    const raw = avatar.root.getObjectByName('J_head')!;
    const faceMesh = avatar.root.getObjectByName('Face') as THREE.Mesh;
    const restQ = raw.getWorldQuaternion(new THREE.Quaternion());
    mixer.setTime(0.5); // quarter period: head pitch +15 deg, torso +8 deg
    avatar.update!(0);
    avatar.root.updateMatrixWorld(true);
    const q = raw.getWorldQuaternion(new THREE.Quaternion());
    // Raw head bone turned by the torso and head pitches together (about the character's X axis).
    expect((q.angleTo(restQ) * 180) / Math.PI).toBeCloseTo(23, 0);
    const jaw = faceMesh.morphTargetInfluences![0];
    // jawOpen 30/119 at 0.5 s, through the VRM 'aa' expression at gain 0.8.
    expect(jaw).toBeCloseTo((0.8 * 30) / 119, 3);
  });
});

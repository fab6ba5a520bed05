import fs from 'node:fs';
import path from 'node:path';
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { describe, expect, it } from 'vitest';
import type { Motion } from '../../src/core/types.ts';
import { FACE_SHAPES } from '../../src/face/face-shapes.ts';
import { synthesizeFace } from '../../src/face/synthesize-face.ts';
import { BONE_NAMES, buildCharacter } from '../../src/render/character.ts';
import { buildLaughClip } from '../../src/render/clip.ts';
import { normalizeBoneName, rigFromObject } from '../../src/render/rig.ts';
import { restBone } from './rest-bone.ts';

const DEG = Math.PI / 180;

/** A test motion: distinct smooth curves per stream (degrees), 125 fps. */
function testMotion(seconds = 3, fps = 125): Motion {
  const n = seconds * fps;
  const streams = Array.from({ length: 6 }, (_, s) => {
    const a = new Float64Array(n);
    for (let k = 0; k < n; k++) a[k] = (4 + 2 * s) * Math.sin(2 * Math.PI * (0.7 + 0.45 * s) * (k / fps) + s);
    return a;
  });
  return { fps, streams };
}

function motionAt(m: Motion, s: number, t: number): number {
  return m.streams[s][Math.round(t * m.fps)];
}

/** Rotation of `node` relative to `ref` in the root frame, as world-aligned delta from rest. */
function worldQuat(o: THREE.Object3D): THREE.Quaternion {
  o.updateWorldMatrix(true, false);
  const q = new THREE.Quaternion();
  o.matrixWorld.decompose(new THREE.Vector3(), q, new THREE.Vector3());
  return q;
}

describe('our character', () => {
  it('has a skinned body and a face carrying every ARKit shape', () => {
    const ch = buildCharacter();
    expect(ch.skeleton.bones.map((b) => b.name)).toEqual([...BONE_NAMES]);
    expect(ch.body.isSkinnedMesh && ch.face.isSkinnedMesh).toBe(true);
    for (const s of FACE_SHAPES) expect(ch.face.morphTargetDictionary![s]).toBeTypeOf('number');
    // Each face shape moves some vertices, by a few millimetres at least.
    const morphs = ch.face.geometry.morphAttributes.position ?? [];
    for (const attr of morphs) {
      let max = 0;
      for (let i = 0; i < attr.array.length; i++) max = Math.max(max, Math.abs(attr.array[i]));
      expect(max, attr.name).toBeGreaterThan(0.004);
    }
    const w = ch.body.geometry.getAttribute('skinWeight');
    for (let i = 0; i < w.count; i++) expect(w.getX(i) + w.getY(i) + w.getZ(i) + w.getW(i)).toBeCloseTo(1, 5);
  });

  it('plays the 6 angles on the head (relative to chest) and torso bones through a mixer', () => {
    const ch = buildCharacter();
    const rig = rigFromObject(ch.root);
    expect(rig.bones.head?.bone).toBe(ch.bones.head);
    expect(rig.bones.torso?.bone).toBe(ch.bones.spine);
    const motion = testMotion();
    const face = synthesizeFace([{ label: 'a', intensity: 'high', start: 0.2, end: 2.5 }], {
      seed: 1,
      duration: 3,
    });
    const clip = buildLaughClip(motion, face, rig);
    expect(clip.duration).toBeCloseTo(3, 5);
    const mixer = new THREE.AnimationMixer(ch.root);
    mixer.clipAction(clip).play();
    for (const t of [0.4, 1.16, 2.72]) {
      mixer.setTime(t);
      const e = new THREE.Euler().setFromQuaternion(ch.bones.head.quaternion, 'YXZ');
      expect(e.x / DEG).toBeCloseTo(motionAt(motion, 0, t), 3);
      expect(e.y / DEG).toBeCloseTo(motionAt(motion, 1, t), 3);
      expect(e.z / DEG).toBeCloseTo(motionAt(motion, 2, t), 3);
      const et = new THREE.Euler().setFromQuaternion(ch.bones.spine.quaternion, 'YXZ');
      expect(et.x / DEG).toBeCloseTo(motionAt(motion, 3, t), 3);
      expect(et.y / DEG).toBeCloseTo(motionAt(motion, 4, t), 3);
      expect(et.z / DEG).toBeCloseTo(motionAt(motion, 5, t), 3);
      const jaw = ch.face.morphTargetInfluences![ch.face.morphTargetDictionary!.jawOpen];
      expect(jaw).toBeCloseTo(face.values[0][Math.round(t * face.fps)], 1);
    }
    // Without audio the shoulders follow the torso (shoulder-rules.ts): both sides lift together
    // (opposite roll signs), the right a little less and later than the left.
    const rolls: number[] = [];
    let together = 0;
    let apart = 0;
    for (let t = 0; t < 3; t += 0.02) {
      mixer.setTime(t);
      const l = new THREE.Euler().setFromQuaternion(ch.bones.leftShoulder.quaternion, 'YXZ').z;
      const r = new THREE.Euler().setFromQuaternion(ch.bones.rightShoulder.quaternion, 'YXZ').z;
      together += -l * r;
      apart += Math.abs(l + r);
      rolls.push(l);
    }
    expect(together).toBeGreaterThan(0);
    expect(apart).toBeGreaterThan(0);
    expect(Math.max(...rolls) - Math.min(...rolls)).toBeGreaterThan(1 * DEG);
  });
});

/** An avatar the test builds itself: Mixamo names and rest rotations unlike ours. */
function oddAvatar(): {
  root: THREE.Group;
  hips: THREE.Bone;
  spine: THREE.Bone;
  neck: THREE.Bone;
  head: THREE.Bone;
} {
  const root = new THREE.Group();
  const hips = restBone('mixamorigHips', [0, 1, 0], [0.3, -0.8, 0.2]);
  const spine = restBone('mixamorigSpine', [0, 0.1, 0], [-1.2, 0.4, 0.9]);
  const neck = restBone('mixamorigNeck', [0, 0.4, 0], [0.5, 0.5, -0.5]);
  const head = restBone('mixamorigHead', [0, 0.1, 0], [2.0, -0.3, 0.1]);
  root.add(hips);
  hips.add(spine);
  spine.add(neck);
  neck.add(head);
  root.rotation.y = 0.6; // the avatar stands turned in the world: deltas stay in its own frame
  return { root, hips, spine, neck, head };
}

describe('retargeting', () => {
  it('normalizes common bone names', () => {
    expect(normalizeBoneName('mixamorig:LeftShoulder')).toBe('leftshoulder');
    expect(normalizeBoneName('Shoulder.L')).toBe('shoulderl');
    expect(normalizeBoneName('J_Bip_C_Head')).toBe('head');
    expect(normalizeBoneName('J_Bip_R_Shoulder')).toBe('rightshoulder');
    expect(normalizeBoneName('rightShoulder')).toBe('rightshoulder');
    expect(normalizeBoneName('DEF-spine')).toBe('spine');
  });

  it('turns bones with arbitrary rest frames about the character axes', () => {
    const av = oddAvatar();
    av.root.updateMatrixWorld(true);
    const rig = rigFromObject(av.root);
    expect(rig.bones.head?.bone).toBe(av.head);
    expect(rig.bones.torso?.bone).toBe(av.spine);
    const rootQ = worldQuat(av.root);
    const restHead = worldQuat(av.head);
    const restNeck = worldQuat(av.neck);
    const restSpine = worldQuat(av.spine);
    const restHips = worldQuat(av.hips);
    const motion = testMotion();
    const clip = buildLaughClip(motion, null, rig);
    const mixer = new THREE.AnimationMixer(av.root);
    mixer.clipAction(clip).play();
    for (const t of [0.48, 1.92]) {
      mixer.setTime(t);
      // Torso delta, in the avatar root's frame: spineWorld = root · D · root⁻¹ · (hips-relative rest).
      const dT = new THREE.Quaternion().setFromEuler(
        new THREE.Euler(
          motionAt(motion, 3, t) * DEG,
          motionAt(motion, 4, t) * DEG,
          motionAt(motion, 5, t) * DEG,
          'YXZ',
        ),
      );
      const hipsNow = worldQuat(av.hips);
      expect(hipsNow.angleTo(restHips)).toBeLessThan(1e-6);
      const expectSpine = rootQ.clone().multiply(dT).multiply(rootQ.clone().invert()).multiply(restSpine);
      expect(worldQuat(av.spine).angleTo(expectSpine)).toBeLessThan(1e-4);
      // Head delta relative to the (rotated) neck frame, expressed about the character axes.
      const dH = new THREE.Quaternion().setFromEuler(
        new THREE.Euler(
          motionAt(motion, 0, t) * DEG,
          motionAt(motion, 1, t) * DEG,
          motionAt(motion, 2, t) * DEG,
          'YXZ',
        ),
      );
      const neckNow = worldQuat(av.neck);
      const torsoRot = neckNow.clone().multiply(restNeck.clone().invert()); // world rotation carried by the chain
      const expectHead = torsoRot
        .clone()
        .multiply(rootQ)
        .multiply(dH)
        .multiply(rootQ.clone().invert())
        .multiply(restHead);
      expect(worldQuat(av.head).angleTo(expectHead)).toBeLessThan(1e-4);
    }
  });

  it('takes an explicit role mapping, and names a missing node', () => {
    const av = oddAvatar();
    const rig = rigFromObject(av.root, { mapping: { torso: 'mixamorigNeck', head: 'mixamorigHead' } });
    expect(rig.bones.torso?.bone).toBe(av.neck);
    expect(() => rigFromObject(av.root, { mapping: { head: 'NoSuchBone' } })).toThrow(/NoSuchBone.*head/);
    // Face mapping: an avatar whose mouth shape has another name.
    const g = new THREE.BoxGeometry();
    g.morphAttributes.position = [g.getAttribute('position').clone()];
    const mesh = new THREE.Mesh(g);
    mesh.name = 'Mouth';
    mesh.morphTargetDictionary = { MouthOpen: 0 };
    mesh.morphTargetInfluences = [0];
    av.head.add(mesh);
    const withFace = rigFromObject(av.root, { faceMapping: { jawOpen: 'MouthOpen' } });
    expect(withFace.face).toEqual([
      { track: 'Mouth.morphTargetInfluences[MouthOpen]', shape: 'jawOpen', gain: 1 },
    ]);
  });

  it('moves the head and torso bones of the third-party RobotExpressive rig', async () => {
    const file = path.resolve('../shared/avatars/RobotExpressive.glb');
    const buf = fs.readFileSync(file);
    const gltf = await new GLTFLoader().parseAsync(
      buf.buffer.slice(buf.byteOffset, buf.byteOffset + buf.byteLength),
      '',
    );
    const root = gltf.scene;
    root.updateMatrixWorld(true);
    const rig = rigFromObject(root);
    expect(rig.bones.head?.bone.name).toBe('Head');
    expect(rig.bones.torso?.bone.name).toBe('Abdomen');
    expect(rig.bones.leftShoulder?.bone.name).toBe('ShoulderL');
    expect(rig.bones.rightUpperArm?.bone.name).toBe('UpperArmR');
    expect(rig.bones.leftLowerArm?.bone.name).toBe('LowerArmL');
    const head = rig.bones.head!.bone;
    const before = worldQuat(head);
    const headPos = new THREE.Vector3().setFromMatrixPosition(head.matrixWorld);
    const mixer = new THREE.AnimationMixer(root);
    mixer.clipAction(buildLaughClip(testMotion(), null, rig)).play();
    mixer.setTime(0.9);
    root.updateMatrixWorld(true);
    expect(worldQuat(head).angleTo(before)).toBeGreaterThan(5 * DEG);
    // The torso bend carries the head: it is displaced, by centimetres on a 1:1 scale rig.
    const after = new THREE.Vector3().setFromMatrixPosition(head.matrixWorld);
    expect(after.distanceTo(headPos)).toBeGreaterThan(0.01);
  });
});

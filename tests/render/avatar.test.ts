import fs from 'node:fs';
import path from 'node:path';
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { describe, expect, it } from 'vitest';
import { avatarRig, faceReport, StandingAvatar } from '../../src/render/avatar.ts';
import { bodyFrame, facingYaw } from '../../src/render/avatar-pose.ts';
import { buildCharacter } from '../../src/render/character.ts';

const ROBOT = path.resolve(import.meta.dirname, '../../../shared/avatars/RobotExpressive.glb');

async function robot(): Promise<THREE.Object3D> {
  const buf = fs.readFileSync(ROBOT);
  const gltf = await new GLTFLoader().parseAsync(
    buf.buffer.slice(buf.byteOffset, buf.byteOffset + buf.byteLength) as ArrayBuffer,
    '',
  );
  return gltf.scene;
}

/** A Mixamo-named T-pose humanoid facing +Z (left arm along +X), with a face mesh on the head. */
function tPose(morphs: string[] = []): THREE.Group {
  const root = new THREE.Group();
  const bone = (name: string, parent: THREE.Object3D, pos: [number, number, number]) => {
    const b = new THREE.Bone();
    b.name = `mixamorig:${name}`;
    b.position.set(...pos);
    parent.add(b);
    return b;
  };
  const hips = bone('Hips', root, [0, 1, 0]);
  const spine = bone('Spine', hips, [0, 0.1, 0]);
  const neck = bone('Neck', spine, [0, 0.4, 0]);
  const head = bone('Head', neck, [0, 0.1, 0]);
  for (const [side, sx] of [
    ['Left', 1],
    ['Right', -1],
  ] as const) {
    const sh = bone(`${side}Shoulder`, spine, [0.05 * sx, 0.35, 0]);
    const arm = bone(`${side}Arm`, sh, [0.12 * sx, 0, 0]);
    const fore = bone(`${side}ForeArm`, arm, [0.28 * sx, 0, 0]);
    bone(`${side}Hand`, fore, [0.25 * sx, 0, 0]);
    const foot = bone(`${side}Foot`, hips, [0.1 * sx, -0.9, 0]);
    bone(`${side}ToeBase`, foot, [0, -0.05, 0.12]);
  }
  if (morphs.length) {
    // A face patch in front of the head: the morphs move it.
    const g = new THREE.PlaneGeometry(0.1, 0.1).translate(0, 0, 0.1);
    g.morphAttributes.position = morphs.map(() => {
      const p = g.getAttribute('position').clone();
      for (let i = 0; i < p.count; i++) p.setY(i, p.getY(i) + 0.01);
      return p;
    });
    const face = new THREE.Mesh(g, new THREE.MeshBasicMaterial());
    face.name = 'face';
    face.updateMorphTargets();
    face.morphTargetDictionary = Object.fromEntries(morphs.map((m, i) => [m, i]));
    head.add(face);
  }
  root.updateMatrixWorld(true);
  return root;
}

const world = (o: THREE.Object3D) => o.getWorldPosition(new THREE.Vector3());

describe('avatar facing and rest pose', () => {
  it('reads the facing from the shoulders and turns a figure facing +X to the camera', () => {
    const a = tPose();
    expect(facingYaw(bodyFrame(a, avatarRig(a)))).toBe(0);
    const turned = tPose();
    turned.rotation.y = Math.PI / 2;
    turned.updateMatrixWorld(true);
    const frame = bodyFrame(turned, avatarRig(turned));
    expect(frame.cue).toBe('sides');
    expect(frame.forward.x).toBeCloseTo(1, 5);
    expect(facingYaw(frame)).toBeCloseTo(-Math.PI / 2, 6);
    // A Z-up export lying on its back: up is read from hips -> head and stood upright.
    const lying = tPose();
    lying.rotation.x = -Math.PI / 2;
    lying.updateMatrixWorld(true);
    const stood = new StandingAvatar(lying);
    const rig = stood.rig;
    const up = world(rig.bones.head!.bone).sub(world(rig.bones.torso!.bone)).normalize();
    expect(up.y).toBeGreaterThan(0.99);
  });

  it('reads the facing from the toes when no left/right pair tells it', () => {
    const a = tPose();
    for (const n of ['LeftShoulder', 'RightShoulder', 'LeftArm', 'RightArm']) {
      const b = a.getObjectByName(`mixamorig:${n}`)!;
      b.name = `x${n.length}${n[0]}`;
    }
    // Feet side by side at the centre line: only their toes say which way is forward.
    for (const n of ['LeftFoot', 'RightFoot']) a.getObjectByName(`mixamorig:${n}`)!.position.x = 0;
    a.rotation.y = Math.PI;
    a.updateMatrixWorld(true);
    const frame = bodyFrame(a, avatarRig(a));
    expect(frame.cue).toBe('toes');
    expect(Math.abs(facingYaw(frame))).toBeCloseTo(Math.PI, 6);
  });

  it('lowers T-pose arms to hang at the sides, forearms forward', () => {
    const stood = new StandingAvatar(tPose());
    expect(stood.relaxed).toEqual(['left', 'right']);
    const r = stood.rig.bones;
    for (const side of ['left', 'right'] as const) {
      const upper = world(r[`${side}UpperArm`]!.bone);
      const elbow = world(r[`${side}LowerArm`]!.bone);
      const hand = world(r[`${side}LowerArm`]!.bone.children[0]);
      const u = elbow.clone().sub(upper).normalize();
      const f = hand.clone().sub(elbow).normalize();
      expect(u.y).toBeLessThan(-0.95);
      expect(f.y).toBeLessThan(-0.7);
      expect(f.z).toBeGreaterThan(0.4);
    }
    // Our own character already stands relaxed: nothing changes.
    expect(new StandingAvatar(buildCharacter().root).relaxed).toEqual([]);
  });

  it('RobotExpressive: faces the camera, its backwards-resting head turned round, arms down', async () => {
    const stood = new StandingAvatar(await robot());
    expect(stood.cue).toBe('sides');
    expect(stood.detectedYaw).toBe(0);
    expect(Math.abs(stood.headTurn)).toBeGreaterThan(150);
    expect(stood.relaxed).toEqual(['left', 'right']);
    stood.root.updateMatrixWorld(true);
    // The face (where its expression morphs act) lies in front of the head, towards +Z.
    const head = world(stood.rig.bones.head!.bone);
    const faceMesh = stood.root.getObjectByName('Head_4')!;
    const face = new THREE.Box3().setFromObject(faceMesh).getCenter(new THREE.Vector3());
    expect(face.z - head.z).toBeGreaterThan(0.05);
    const box = new THREE.Box3().setFromObject(stood.root);
    expect(box.max.y - box.min.y).toBeCloseTo(1.75, 2);
    expect(box.min.y).toBeCloseTo(0, 3);
    // Turning by hand: 180 degrees shows its back.
    stood.setYaw(Math.PI);
    stood.root.updateMatrixWorld(true);
    const head2 = world(stood.rig.bones.head!.bone);
    const face2 = new THREE.Box3().setFromObject(faceMesh).getCenter(new THREE.Vector3());
    expect(face2.z - head2.z).toBeLessThan(-0.05);
  });
});

describe('avatar expressions', () => {
  it('says which of the robot expressions are driven, and drives one through a mapping', async () => {
    const model = await robot();
    const plain = faceReport(model, avatarRig(model));
    expect(plain.driven).toEqual([]);
    expect(plain.unused.sort()).toEqual(['Angry', 'Sad', 'Surprised']);
    const mapped = avatarRig(model, { faceMapping: { jawOpen: 'Surprised' } });
    expect(mapped.face.length).toBe(3); // three head meshes carry the morph
    expect(faceReport(model, mapped)).toEqual({ driven: ['jawOpen <- Surprised'], unused: ['Angry', 'Sad'] });
  });

  it('finds VRoid and VRM-preset morph names, one shape per target', () => {
    const a = tPose(['Fcl_MTH_A', 'blink', 'happy', 'Angry']);
    const rig = avatarRig(a);
    const report = faceReport(a, rig);
    expect(report.driven).toEqual([
      'jawOpen <- Fcl_MTH_A',
      'mouthSmileLeft <- happy',
      'eyeBlinkLeft <- blink',
    ]);
    expect(report.unused).toEqual(['Angry']);
    expect(rig.face.find((f) => f.shape === 'jawOpen')?.gain).toBeCloseTo(0.8);
  });

  it('keeps ARKit names first', () => {
    const a = tPose(['jawOpen', 'aa']);
    expect(faceReport(a, avatarRig(a)).driven).toEqual(['jawOpen']);
  });
});

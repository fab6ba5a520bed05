/**
 * laughmotion/three in Node (no DOM): attaching to a glTF and to a VRM, the clip, and playback on
 * a fake audio clock, alone, blended with the user's own action, and additive.
 */
import fs from 'node:fs';
import path from 'node:path';
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { describe, expect, it } from 'vitest';
import type { Laugh } from '../../src/laugh.ts';
import { attach, buildCharacter, LaughPlayback, laughClip, type VrmLike } from '../../src/three/index.ts';

const DEG = Math.PI / 180;

/** A 3 s laugh: head pitch 10 sin(2 pi t) degrees, torso pitch 3 t, jaw opening 0.5. */
function testLaugh(): Pick<Laugh, 'motion' | 'face'> {
  const n = 375;
  const streams = Array.from({ length: 6 }, () => new Float64Array(n));
  for (let i = 0; i < n; i++) {
    streams[0][i] = 10 * Math.sin((2 * Math.PI * i) / 125);
    streams[3][i] = (3 * i) / 125;
  }
  const nf = 180;
  return {
    motion: { fps: 125, streams },
    face: { fps: 60, names: ['jawOpen'], values: [new Float32Array(nf).fill(0.5)] },
  };
}

/** An audio context whose clock the test sets; no sound. */
function fakeClock(): BaseAudioContext & { currentTime: number } {
  return { currentTime: 0, destination: null } as unknown as BaseAudioContext & { currentTime: number };
}

const headPitch = (q: THREE.Quaternion) => new THREE.Euler().setFromQuaternion(q, 'YXZ').x / DEG;

describe('laughmotion/three', () => {
  it('follows the audio clock and ends with it', async () => {
    const character = buildCharacter();
    const target = attach(character.root);
    const head = target.rig.bones.head?.bone as THREE.Object3D;
    const ctx = fakeClock();
    const clip = laughClip(testLaugh(), target);
    const playback = new LaughPlayback(ctx, target.mixer, clip, null, { destination: null, fade: 0 });
    await playback.play();
    for (const t of [0.25, 0.5, 1.25]) {
      ctx.currentTime = t;
      playback.sync();
      target.update(1 / 60);
      expect(headPitch(head.quaternion)).toBeCloseTo(10 * Math.sin(2 * Math.PI * t), 1);
    }
    // Audio clock past the end: the playback ends and the action stops.
    ctx.currentTime = 3.5;
    playback.sync();
    expect(playback.isPlaying).toBe(false);
  });

  it("shrugs the shoulders with the laugh's energy pulses when the laugh carries its audio features", () => {
    const character = buildCharacter();
    const target = attach(character.root);
    const laugh = testLaugh();
    const n = laugh.motion.streams[0].length;
    // 4.5 Hz energy pulses, 30 dB deep.
    const energyDb = Float64Array.from(
      { length: n },
      (_, k) => 40 + 30 * Math.max(0, Math.sin((2 * Math.PI * 4.5 * k) / 125)),
    );
    const features = { fps: 125, pitchHz: new Float64Array(n), energyDb };
    const shoulder = (clip: THREE.AnimationClip) =>
      clip.tracks.filter((tr) => /shoulder/i.test(tr.name)).flatMap((tr) => Array.from(tr.values));
    const without = shoulder(laughClip(laugh, target));
    const withEnergy = shoulder(laughClip({ ...laugh, features }, target));
    expect(withEnergy.length).toBeGreaterThan(0);
    expect(withEnergy.length).toBe(without.length);
    let diff = 0;
    for (let i = 0; i < without.length; i++) diff = Math.max(diff, Math.abs(withEnergy[i] - without[i]));
    expect(diff).toBeGreaterThan(1e-3);
  });

  it('additive play adds the laugh to the pose of the user animation', async () => {
    const target = attach(buildCharacter().root);
    const head = target.rig.bones.head?.bone as THREE.Object3D;
    const bent = new THREE.Quaternion().setFromEuler(new THREE.Euler(0, 20 * DEG, 0, 'YXZ'));
    const idle = new THREE.AnimationClip('idle', 1, [
      new THREE.QuaternionKeyframeTrack('head.quaternion', [0, 1], [...bent.toArray(), ...bent.toArray()]),
    ]);
    target.mixer.clipAction(idle).play();
    const ctx = fakeClock();
    const playback = new LaughPlayback(ctx, target.mixer, laughClip(testLaugh(), target), null, {
      destination: null,
      additive: true,
      fade: 0,
    });
    await playback.play();
    ctx.currentTime = 0.25;
    playback.sync();
    target.update(1 / 60);
    const e = new THREE.Euler().setFromQuaternion(head.quaternion, 'YXZ');
    expect(e.y / DEG).toBeCloseTo(20, 0);
    expect(e.x / DEG).toBeCloseTo(10, 0);
  });

  it('attaches to a glTF humanoid (RobotExpressive) and drives its head', async () => {
    const buf = fs.readFileSync(
      path.resolve(import.meta.dirname, '../../../shared/avatars/RobotExpressive.glb'),
    );
    const gltf = await new GLTFLoader().parseAsync(
      buf.buffer.slice(buf.byteOffset, buf.byteOffset + buf.byteLength),
      '',
    );
    const target = attach(gltf);
    expect(target.rig.bones.head?.bone.name).toBe('Head');
    const head = target.rig.bones.head?.bone as THREE.Object3D;
    const before = head.getWorldQuaternion(new THREE.Quaternion());
    target.mixer.clipAction(laughClip(testLaugh(), target)).play();
    target.mixer.setTime(0.25);
    gltf.scene.updateMatrixWorld(true);
    expect(head.getWorldQuaternion(new THREE.Quaternion()).angleTo(before)).toBeGreaterThan(5 * DEG);
  });

  it('attaches to a VRM: humanoid bones and expressions, and updates it every frame', () => {
    const character = buildCharacter();
    // A VRM's meshes seldom carry the ARKit name (when they do, the ARKit morph is used, not both).
    delete character.face.morphTargetDictionary!.jawOpen;
    let updated = 0;
    const vrm: VrmLike = {
      scene: character.root,
      humanoid: { getNormalizedBoneNode: (name) => character.root.getObjectByName(name) ?? null },
      expressionManager: {
        getExpressionTrackName: (name) => (name === 'aa' ? 'face.morphTargetInfluences[jawOpen]' : null),
      },
      update: () => {
        updated++;
      },
    };
    const target = attach({ scene: character.root, userData: { vrm } });
    expect(target.vrm).toBe(vrm);
    expect(target.rig.bones.torso?.bone.name).toBe('spine');
    expect(
      target.rig.face.some((f) => f.track === 'face.morphTargetInfluences[jawOpen]' && f.gain === 0.8),
    ).toBe(true);
    target.update(1 / 60);
    expect(updated).toBe(1);
  });
});

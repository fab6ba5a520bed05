import * as THREE from 'three';
import { describe, expect, it } from 'vitest';
import { AudioClockedPlayer } from '../../src/render/audio-clocked-player.ts';

/** A stand-in AudioContext whose clock the test moves, recording what the player schedules. */
class FakeContext {
  currentTime = 10;
  state = 'running';
  destination = {};
  started: { when: number; offset: number; loop: boolean }[] = [];
  stopped = 0;
  createGain() {
    return { connect() {}, disconnect() {}, gain: { value: 1 } };
  }
  createBufferSource() {
    const ctx = this;
    return {
      buffer: null as unknown,
      loop: false,
      loopStart: 0,
      loopEnd: 0,
      connect() {},
      disconnect() {},
      start(when: number, offset: number) {
        ctx.started.push({ when, offset, loop: this.loop });
      },
      stop() {
        ctx.stopped++;
      },
    };
  }
  async resume() {}
}

function rig(duration: number) {
  const obj = new THREE.Object3D();
  obj.name = 'node';
  const clip = new THREE.AnimationClip('c', duration, [
    new THREE.NumberKeyframeTrack('node.position[x]', [0, duration], [0, duration]),
  ]);
  const mixer = new THREE.AnimationMixer(obj);
  mixer.clipAction(clip).play();
  return { obj, mixer };
}

describe('AudioClockedPlayer', () => {
  it('takes the playhead from the audio clock and poses the mixers there', async () => {
    const ctx = new FakeContext();
    const player = new AudioClockedPlayer(ctx as unknown as AudioContext);
    const { obj, mixer } = rig(4);
    player.setMixers([mixer]);
    player.setAudio({ duration: 4 } as AudioBuffer);
    await player.play();
    expect(ctx.started).toEqual([{ when: 10, offset: 0, loop: false }]);
    ctx.currentTime = 11.25;
    expect(player.tick()).toBeCloseTo(1.25, 9);
    expect(obj.position.x).toBeCloseTo(1.25, 6);
    // Seeking while playing restarts the sound at the new offset, and the clock follows it.
    player.seek(3);
    expect(ctx.started.at(-1)).toEqual({ when: 11.25, offset: 3, loop: false });
    ctx.currentTime = 11.75;
    expect(player.tick()).toBeCloseTo(3.5, 9);
    // At the end it stops and holds the last pose.
    let ended = 0;
    player.onEnded = () => ended++;
    ctx.currentTime = 13;
    expect(player.tick()).toBe(4);
    expect(ended).toBe(1);
    expect(player.isPlaying).toBe(false);
    expect(obj.position.x).toBeCloseTo(4, 3);
  });

  it('pauses, resumes from the same place and wraps when looping', async () => {
    const ctx = new FakeContext();
    const player = new AudioClockedPlayer(ctx as unknown as AudioContext, { loop: true });
    const { obj, mixer } = rig(2);
    player.setMixers([mixer]);
    player.setAudio({ duration: 2 } as AudioBuffer);
    await player.play();
    expect(ctx.started.at(-1)!.loop).toBe(true);
    ctx.currentTime = 10 + 2.5;
    expect(player.tick()).toBeCloseTo(0.5, 9);
    expect(obj.position.x).toBeCloseTo(0.5, 6);
    player.pause();
    ctx.currentTime = 20;
    expect(player.tick()).toBeCloseTo(0.5, 9);
    await player.play();
    expect(ctx.started.at(-1)!.offset).toBeCloseTo(0.5, 9);
    ctx.currentTime = 20.25;
    expect(player.tick()).toBeCloseTo(0.75, 9);
  });

  it('runs silently on the same clock when there is no sound', async () => {
    const ctx = new FakeContext();
    const player = new AudioClockedPlayer(ctx as unknown as AudioContext);
    const { mixer } = rig(3);
    player.setMixers([mixer]);
    player.setAudio(null, 3);
    await player.play();
    expect(ctx.started.length).toBe(0);
    ctx.currentTime = 12;
    expect(player.tick()).toBeCloseTo(2, 9);
  });

  it('plays muted on the wall clock while the context is suspended (a greeting before any click)', async () => {
    const ctx = new FakeContext();
    ctx.state = 'suspended';
    // A suspended context's clock stands still; resume() is not called for a muted play.
    let resumed = 0;
    ctx.resume = async () => {
      resumed++;
    };
    const player = new AudioClockedPlayer(ctx as unknown as AudioContext);
    const { obj, mixer } = rig(4);
    player.setMixers([mixer]);
    player.setAudio({ duration: 4 } as AudioBuffer);
    await player.play({ muted: true });
    expect(resumed).toBe(0);
    expect(player.muted).toBe(true);
    expect(ctx.started).toEqual([]);
    const t0 = player.tick();
    await new Promise((r) => setTimeout(r, 120));
    const t1 = player.tick();
    expect(t1 - t0).toBeGreaterThan(0.08);
    expect(obj.position.x).toBeCloseTo(t1, 6);
    player.pause();
    expect(player.muted).toBe(false);
    // With sound: the context is resumed and the sound starts where the muted play stopped.
    ctx.state = 'running';
    await player.play();
    expect(resumed).toBe(0);
    expect(ctx.started).toHaveLength(1);
    expect(ctx.started[0].offset).toBeCloseTo(t1, 1);
  });
});

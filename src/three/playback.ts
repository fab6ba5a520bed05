/**
 * A laugh clip played in sync with its sound on the AudioContext clock, as an ordinary
 * AnimationAction of the target's mixer: the action is paused and its time set from
 * `ctx.currentTime` on every update, so the user's own actions on the same mixer keep running
 * (and blend) while the laugh cannot drift from the audio.
 */
import * as THREE from 'three';

export interface LaughPlaybackOptions {
  /** Blend in over this many seconds at start and out at the end (default 0.25). */
  fade?: number;
  /** Play additively on top of the user's animation (default false: blend by weight). */
  additive?: boolean;
  /** Where the sound goes (default ctx.destination); null plays the motion silently. */
  destination?: AudioNode | null;
  onEnded?: () => void;
}

export class LaughPlayback {
  readonly action: THREE.AnimationAction;
  readonly ctx: BaseAudioContext;
  private readonly buffer: AudioBuffer | null;
  private readonly options: LaughPlaybackOptions;
  private source: AudioBufferSourceNode | null = null;
  private origin = 0;
  private playing = false;
  private ended = false;

  constructor(
    ctx: BaseAudioContext,
    mixer: THREE.AnimationMixer,
    clip: THREE.AnimationClip,
    buffer: AudioBuffer | null,
    options: LaughPlaybackOptions = {},
  ) {
    this.ctx = ctx;
    this.buffer = buffer;
    this.options = options;
    const c = options.additive ? additiveOf(clip) : clip;
    this.action = mixer.clipAction(
      c,
      undefined,
      options.additive ? THREE.AdditiveAnimationBlendMode : THREE.NormalAnimationBlendMode,
    );
    this.action.setLoop(THREE.LoopOnce, 1);
    this.action.clampWhenFinished = true;
  }

  /** Seconds into the laugh, read from the audio clock. */
  get time(): number {
    return this.playing ? Math.max(0, this.ctx.currentTime - this.origin) : 0;
  }

  get isPlaying(): boolean {
    return this.playing;
  }

  /** Starts the sound and the motion together. */
  async play(): Promise<void> {
    // A realtime context waits for a user gesture (an OfflineAudioContext's resume means something else).
    if (
      typeof AudioContext !== 'undefined' &&
      this.ctx instanceof AudioContext &&
      this.ctx.state === 'suspended'
    )
      await this.ctx.resume();
    this.stop();
    const dest = this.options.destination === undefined ? this.ctx.destination : this.options.destination;
    if (this.buffer && dest) {
      const src = this.ctx.createBufferSource();
      src.buffer = this.buffer;
      src.connect(dest);
      src.start();
      this.source = src;
    }
    this.origin = this.ctx.currentTime;
    this.playing = true;
    this.ended = false;
    this.action.reset();
    this.action.paused = true;
    this.action.play();
    this.sync();
  }

  stop(): void {
    if (this.source) {
      try {
        this.source.stop();
      } catch {
        // Already stopped.
      }
      this.source.disconnect();
      this.source = null;
    }
    this.playing = false;
    this.action.stop();
  }

  /** Sets the action to the audio clock; call before mixer.update each frame (LaughTarget.update). */
  sync(): void {
    if (!this.playing) return;
    const d = this.action.getClip().duration;
    const t = this.time;
    const fade = this.options.fade ?? 0.25;
    this.action.time = Math.min(t, d);
    this.action.weight = fade > 0 ? Math.min(1, t / fade, Math.max(0, d - t) / fade) : 1;
    if (t >= d && !this.ended) {
      this.ended = true;
      this.playing = false;
      this.action.stop();
      this.options.onEnded?.();
    }
  }
}

/** The clip as differences from the rest pose (its bones' rest rotations are in the rig). */
function additiveOf(clip: THREE.AnimationClip): THREE.AnimationClip {
  return THREE.AnimationUtils.makeClipAdditive(clip.clone(), 0, restClipOf(clip));
}

/** A one-frame clip of the rest pose, read from the clip's own bindings at time 0 of a zero laugh. */
function restClipOf(clip: THREE.AnimationClip): THREE.AnimationClip {
  const rest = clip.userData?.rest as THREE.AnimationClip | undefined;
  if (!rest) throw new Error(`${clip.name}: additive play needs a clip made by laughClip()`);
  return rest;
}

import type * as THREE from 'three';

/**
 * Plays an AudioBuffer and drives AnimationMixers from the AudioContext clock (the Tone.js Draw
 * pattern: visuals read the audio clock on each animation frame), so sound and motion cannot drift.
 * Without audio (e.g. a motion-only take) the same clock runs silently. A muted play (a greeting
 * before the visitor has clicked) runs on the wall clock while the browser keeps the AudioContext
 * suspended, since a suspended context's clock stands still. The context may be given as a function:
 * it is then made on first need (a muted play before any sound needs none; a page's first AudioContext
 * starts the browser's audio service, which takes a quarter of a second on a loaded machine).
 */
export interface PlayerOptions {
  loop?: boolean;
  /** Called on every tick with the playhead in seconds. */
  onTime?: (t: number) => void;
  /** Called when playback stops at the end (no loop). */
  onEnded?: () => void;
}

export class AudioClockedPlayer {
  private context: AudioContext | null;
  private readonly makeContext: () => AudioContext;
  private buffer: AudioBuffer | null = null;
  private source: AudioBufferSourceNode | null = null;
  private gainNode: GainNode | null = null;
  private mixers: THREE.AnimationMixer[] = [];
  /** Audio-clock time at which playhead 0 would have played. */
  private origin = 0;
  private pausedAt = 0;
  private playing = false;
  private mutedPlay = false;
  /** The clock is performance.now(): a muted play while the context is suspended. */
  private wall = false;
  duration = 0;
  /** The playhead the mixers were last set to (the pose on screen). */
  appliedTime = 0;
  loop: boolean;
  onTime?: (t: number) => void;
  onEnded?: () => void;

  constructor(ctx: AudioContext | (() => AudioContext), options: PlayerOptions = {}) {
    this.context = typeof ctx === 'function' ? null : ctx;
    this.makeContext = typeof ctx === 'function' ? ctx : () => ctx;
    this.loop = options.loop ?? false;
    this.onTime = options.onTime;
    this.onEnded = options.onEnded;
  }

  get ctx(): AudioContext {
    this.context ??= this.makeContext();
    return this.context;
  }

  private get gain(): GainNode {
    if (!this.gainNode) {
      this.gainNode = this.ctx.createGain();
      this.gainNode.connect(this.ctx.destination);
    }
    return this.gainNode;
  }

  /** The node the sound goes through (e.g. to tap it for a recording). */
  get output(): AudioNode {
    return this.gain;
  }

  get isPlaying(): boolean {
    return this.playing;
  }

  /** Playing without sound (play({ muted: true })). */
  get muted(): boolean {
    return this.playing && this.mutedPlay;
  }

  private now(): number {
    return this.wall ? performance.now() / 1000 : this.ctx.currentTime;
  }

  setMixers(mixers: THREE.AnimationMixer[]): void {
    this.mixers = mixers;
    this.apply(this.time);
  }

  /** Sets the sound; the duration is the longer of the sound and `minDuration` (the motion). */
  setAudio(buffer: AudioBuffer | null, minDuration = 0): void {
    this.stopSource();
    this.buffer = buffer;
    this.duration = Math.max(buffer?.duration ?? 0, minDuration);
    this.playing = false;
    this.pausedAt = 0;
    this.apply(0);
  }

  /** Playhead in seconds, read from the audio clock while playing. */
  get time(): number {
    if (!this.playing) return this.pausedAt;
    const t = this.now() - this.origin;
    if (this.loop && this.duration > 0) return t % this.duration;
    return Math.min(t, this.duration);
  }

  /**
   * Sets the sound of what is loaded without moving the playhead or stopping (e.g. a greeting whose
   * sound is decoded after its motion has started); the duration may grow to the sound's.
   */
  attachAudio(buffer: AudioBuffer): void {
    const t = this.time;
    this.stopSource();
    this.buffer = buffer;
    this.duration = Math.max(this.duration, buffer.duration);
    if (this.playing) {
      this.startSource(t);
      this.origin = this.now() - t;
    }
  }

  /** Plays from the playhead; `muted` plays the motion without sound and without waiting for the context. */
  async play(options: { muted?: boolean } = {}): Promise<void> {
    if (this.playing || this.duration <= 0) return;
    const muted = options.muted ?? false;
    if (!muted && this.ctx.state === 'suspended') await this.ctx.resume();
    if (this.playing) return;
    this.mutedPlay = muted;
    // A muted play does not make the context: it runs on the wall clock until there is one running.
    this.wall = muted && this.context?.state !== 'running';
    if (!this.wall) this.gain.gain.value = muted ? 0 : 1;
    const from = this.pausedAt >= this.duration ? 0 : this.pausedAt;
    this.startSource(from);
    this.origin = this.now() - from;
    this.playing = true;
  }

  pause(): void {
    if (!this.playing) return;
    this.pausedAt = this.time;
    this.playing = false;
    this.stopSource();
    this.apply(this.pausedAt);
  }

  seek(t: number): void {
    const to = Math.min(Math.max(0, t), this.duration);
    if (this.playing) {
      this.stopSource();
      this.startSource(to);
      this.origin = this.now() - to;
    } else {
      this.pausedAt = to;
      this.apply(to);
    }
  }

  setLoop(loop: boolean): void {
    const t = this.time;
    this.loop = loop;
    if (this.playing) this.seek(t);
  }

  /** Call once per animation frame. */
  tick(): number {
    const t = this.time;
    if (this.playing && !this.loop && t >= this.duration) {
      this.playing = false;
      this.pausedAt = this.duration;
      this.stopSource();
      this.apply(this.duration);
      this.onEnded?.();
      return this.duration;
    }
    this.apply(t);
    return t;
  }

  private apply(t: number): void {
    // Clamp just inside the clip so the last pose holds instead of wrapping to the first.
    const tt = Math.min(t, Math.max(0, this.duration - 1e-4));
    for (const m of this.mixers) m.setTime(tt);
    this.appliedTime = tt;
    this.onTime?.(t);
  }

  private startSource(from: number): void {
    if (!this.buffer || this.wall) return;
    const src = this.ctx.createBufferSource();
    src.buffer = this.buffer;
    src.connect(this.gain);
    if (this.loop) {
      src.loop = true;
      src.loopStart = 0;
      src.loopEnd = this.duration;
    }
    if (from < this.buffer.duration || this.loop) src.start(this.ctx.currentTime, from);
    this.source = src;
  }

  private stopSource(): void {
    if (!this.source) return;
    try {
      this.source.stop();
    } catch {
      // Already stopped.
    }
    this.source.disconnect();
    this.source = null;
  }
}

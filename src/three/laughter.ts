/**
 * The few lines a web developer needs: load the models, make a laugh from audio, turn it into an
 * AnimationClip for any attached avatar, play it on the audio clock.
 */
import type * as THREE from 'three';
import type { AudioData, PhoneSegment } from '../core/types.ts';
import { type Laugh, type LaughOptions, laughFromAudio } from '../laugh.ts';
import type { Bundle } from '../models/bundle.ts';
import { buildLaughClip, type ClipOptions } from '../render/clip.ts';
import type { PhoneModel } from '../transcription/phone-model.ts';
import { audioBufferToAudioData, decodeAudioUrl } from './audio.ts';
import { loadBundle, loadPhoneModelFromUrl, type PhoneModelUrls } from './models.ts';
import { LaughPlayback, type LaughPlaybackOptions } from './playback.ts';
import type { LaughTarget } from './target.ts';

export interface LaughterOptions {
  /** A bundle URL (default: the shipped models/default.json) or a parsed bundle. */
  bundle?: string | URL | Bundle;
  /** Where the pseudo-phoneme recognizer comes from (loaded on the first laugh without phones). */
  phoneModel?: PhoneModelUrls | PhoneModel;
}

/** A laugh made from a sound: the motion, the face and, for playback, the decoded audio. */
export interface AudioLaugh extends Laugh {
  audio: AudioBuffer | null;
}

export type LaughAudioSource = AudioBuffer | string | URL;

export interface MakeLaughOptions extends Omit<LaughOptions, 'phoneModel' | 'features'> {
  /** Decodes a URL source (required for URLs). */
  ctx?: BaseAudioContext;
  phones?: PhoneSegment[];
}

const isBundle = (b: unknown): b is Bundle =>
  typeof b === 'object' && b !== null && (b as Bundle).format === 'laughmotion-bundle';
const isPhoneModel = (p: unknown): p is PhoneModel =>
  typeof p === 'object' && p !== null && 'classifier' in p && 'sidecar' in p;

export class Laughter {
  readonly bundle: Bundle;
  private phoneModelSource: PhoneModelUrls | PhoneModel;
  private phoneModelPromise: Promise<PhoneModel> | null = null;

  private constructor(bundle: Bundle, phoneModel: PhoneModelUrls | PhoneModel) {
    this.bundle = bundle;
    this.phoneModelSource = phoneModel;
  }

  /** Loads the bundle (default: the shipped one); the phone recognizer loads on first use. */
  static async load(options: LaughterOptions = {}): Promise<Laughter> {
    const b = options.bundle;
    const bundle = isBundle(b) ? b : await loadBundle(b);
    return new Laughter(bundle, options.phoneModel ?? {});
  }

  /** The pseudo-phoneme recognizer (onnxruntime-web, fetched once). */
  phoneModel(): Promise<PhoneModel> {
    const src = this.phoneModelSource;
    this.phoneModelPromise ??= isPhoneModel(src) ? Promise.resolve(src) : loadPhoneModelFromUrl(src);
    return this.phoneModelPromise;
  }

  /** Analyses, transcribes (unless `phones` are given) and synthesizes a laugh. */
  async laughFromAudioData(audio: AudioData, options: LaughOptions = {}): Promise<Laugh> {
    const phoneModel = options.phones ? undefined : await this.phoneModel();
    return laughFromAudio(audio, this.bundle, { ...options, ...(phoneModel ? { phoneModel } : {}) });
  }

  /** A laugh from an AudioBuffer or the URL of a sound file (decoded with `options.ctx`). */
  async laugh(source: LaughAudioSource, options: MakeLaughOptions = {}): Promise<AudioLaugh> {
    let buffer: AudioBuffer;
    if (typeof source === 'string' || source instanceof URL) {
      if (!options.ctx)
        throw new Error(`${String(source)}: decoding a URL needs options.ctx (an AudioContext)`);
      buffer = await decodeAudioUrl(options.ctx, source);
    } else buffer = source;
    const { ctx: _ctx, ...rest } = options;
    const laugh = await this.laughFromAudioData(audioBufferToAudioData(buffer), {
      name: typeof source === 'object' && !(source instanceof URL) ? 'audio' : String(source),
      ...rest,
    });
    return { ...laugh, audio: buffer };
  }

  /** The laugh as an ordinary AnimationClip for `target` (bones, and the face where it has one). */
  clip(laugh: Laugh, target: LaughTarget, options: ClipOptions = {}): THREE.AnimationClip {
    return laughClip(laugh, target, options);
  }

  /** Makes the clip and plays it with the laugh's sound on `ctx`'s clock (call target.update per frame). */
  async play(
    ctx: BaseAudioContext,
    laugh: AudioLaugh,
    target: LaughTarget,
    options: LaughPlaybackOptions & ClipOptions = {},
  ): Promise<LaughPlayback> {
    const playback = new LaughPlayback(
      ctx,
      target.mixer,
      this.clip(laugh, target, options),
      laugh.audio,
      options,
    );
    track(target, playback);
    await playback.play();
    return playback;
  }

  /** Frees the phone recognizer's session. */
  async dispose(): Promise<void> {
    if (this.phoneModelPromise && !isPhoneModel(this.phoneModelSource))
      await (await this.phoneModelPromise).classifier.release();
    this.phoneModelPromise = null;
  }
}

/**
 * Motion + face -> AnimationClip for the target's rig (clip.userData.rest: its rest pose, for additive play).
 * With the laugh's audio features the shoulders shrug with its energy pulses (shoulder-rules.ts).
 */
export function laughClip(
  laugh: Pick<Laugh, 'motion' | 'face'> & Partial<Pick<Laugh, 'features'>>,
  target: LaughTarget,
  options: ClipOptions = {},
): THREE.AnimationClip {
  const clip = buildLaughClip(laugh.motion, laugh.face, target.rig, {
    fps: 60,
    energy: laugh.features ?? null,
    ...options,
  });
  const still = {
    fps: laugh.motion.fps,
    streams: laugh.motion.streams.map(() => new Float64Array(2)),
  };
  const face = { ...laugh.face, values: laugh.face.values.map(() => new Float32Array(2)) };
  clip.userData = {
    ...clip.userData,
    rest: buildLaughClip(still, face, target.rig, { fps: 60, name: 'rest' }),
  };
  return clip;
}

/** Playbacks of a target, synced from its update(). */
const playbacks = new WeakMap<LaughTarget, Set<LaughPlayback>>();

function track(target: LaughTarget, playback: LaughPlayback): void {
  let set = playbacks.get(target);
  if (!set) {
    const s = new Set<LaughPlayback>();
    set = s;
    playbacks.set(target, s);
    const update = target.update.bind(target);
    target.update = (delta: number) => {
      for (const p of s) {
        p.sync();
        if (!p.isPlaying) s.delete(p);
      }
      update(delta);
    };
  }
  set.add(playback);
}

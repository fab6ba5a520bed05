/**
 * laughmotion/three: laughter on a three.js character. Load the models, attach to an object (our
 * character, a glTF/GLB humanoid or a VRM), make a laugh from an AudioBuffer, a URL or a
 * microphone, and play it as an ordinary AnimationClip on the AudioContext clock.
 *
 *     const laughter = await Laughter.load();
 *     const target = attach(gltf);                       // or attach(buildCharacter().root)
 *     const laugh = await laughter.laugh('laugh.wav', { ctx });
 *     await laughter.play(ctx, laugh, target);           // then target.update(dt) every frame
 *
 * @module laughmotion/three
 */
export {
  Laughter,
  laughClip,
  type AudioLaugh,
  type LaughAudioSource,
  type LaughterOptions,
  type MakeLaughOptions,
} from './laughter.ts';
export {
  attach,
  loadAvatar,
  type AttachOptions,
  type AttachSource,
  type TargetFacing,
  type GltfLike,
  type LaughTarget,
  type VrmLike,
} from './target.ts';
export { LaughPlayback, type LaughPlaybackOptions } from './playback.ts';
export { MicrophoneLaugh, type MicrophoneOptions } from './microphone.ts';
export { audioBufferToAudioData, decodeAudioUrl } from './audio.ts';
export { laughToGlb, objectToGlb } from './export-glb.ts';
export {
  defaultModelUrls,
  loadBundle,
  loadOrtWasm,
  loadPhoneModelFromUrl,
  type PhoneModelUrls,
} from './models.ts';
// The building blocks, for custom set-ups.
export { buildCharacter, PALETTES, type Character, type Palette } from '../render/character.ts';
export {
  DEFAULT_BONE_CANDIDATES,
  normalizeBoneName,
  rigFromObject,
  ROLES,
  type FaceBinding,
  type Rig,
  type RigBone,
  type RigOptions,
  type Role,
} from '../render/rig.ts';
export {
  avatarRig,
  faceReport,
  StandingAvatar,
  type FaceReport,
  type StandOptions,
} from '../render/avatar.ts';
export { breathing, buildLaughClip, type ClipOptions } from '../render/clip.ts';
export { AudioClockedPlayer, type PlayerOptions } from '../render/audio-clocked-player.ts';
export type { Laugh, LaughOptions } from '../laugh.ts';

/**
 * Audio in, laugh out: the whole pipeline of the demo page (pitch and energy, pseudo-phonemes,
 * motion, face) as one DOM-free call, for the CLI, `laughmotion/three` and library users.
 */
import { extractFeatures } from './analysis/features.ts';
import type { AudioData, AudioFeatures, Motion, PhoneSegment } from './core/types.ts';
import type { FaceTrack } from './face/face-shapes.ts';
import { synthesizeFace } from './face/synthesize-face.ts';
import type { Bundle, ModelType } from './models/bundle.ts';
import { synthesize } from './synthesis/synthesize.ts';
import type { PhoneModel } from './transcription/phone-model.ts';

export interface LaughOptions {
  /** Default 'ctplhmm'. */
  model?: ModelType;
  /** Default 1; the same seed gives the same laugh everywhere. */
  seed?: number;
  /** Phones from a TextGrid; without them `phoneModel` transcribes the audio. */
  phones?: PhoneSegment[];
  /** The pseudo-phoneme recognizer, needed when `phones` is not given. */
  phoneModel?: PhoneModel;
  /** Pitch and energy already computed for this audio (e.g. by analyseAudioParallel). */
  features?: AudioFeatures;
  /** Motion gain around the rest pose (see SynthesisOptions.expressiveness). */
  expressiveness?: number;
  /** Name used in error messages (e.g. the file name). */
  name?: string;
}

export interface Laugh {
  motion: Motion;
  face: FaceTrack;
  phones: PhoneSegment[];
  /** 'planned': drawn by the laugh planner (planned-laugh.ts), not taken from a recording. */
  phonesSource: 'given' | 'transcribed' | 'planned';
  features: AudioFeatures;
  /** Seconds of audio. */
  duration: number;
  model: ModelType;
  seed: number;
}

/** Synthesizes the head, torso and face motion of a laugh from its audio. */
export async function laughFromAudio(
  audio: AudioData,
  bundle: Bundle,
  options: LaughOptions = {},
): Promise<Laugh> {
  const name = options.name ?? 'audio';
  const model = options.model ?? 'ctplhmm';
  const seed = options.seed ?? 1;
  const features = options.features ?? extractFeatures(audio, { source: name });
  const duration = (audio.channels[0]?.length ?? 0) / audio.sampleRate;
  let phones = options.phones;
  const phonesSource = phones ? 'given' : 'transcribed';
  if (!phones) {
    if (!options.phoneModel)
      throw new Error(`${name}: no phones given and no phoneModel to transcribe the audio with`);
    // Loaded on demand so that synthesis from given phones never pulls in onnxruntime.
    const { transcribe } = await import('./transcription/transcribe.ts');
    phones = await transcribe(audio, options.phoneModel, { acoustic: features, name });
  }
  const motion = synthesize(
    bundle,
    { phones, features },
    {
      model,
      seed,
      ...(options.expressiveness === undefined ? {} : { expressiveness: options.expressiveness }),
    },
  );
  const face = synthesizeFace(phones, {
    seed,
    duration,
    energyDb: features.energyDb,
    energyFps: features.fps,
  });
  return { motion, face, phones, phonesSource, features, duration, model, seed };
}

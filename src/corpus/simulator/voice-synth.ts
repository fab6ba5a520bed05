/**
 * The simulator's voice settings (stored whole in corpus.json) and the adapter to the library's
 * source-filter voice (src/voice), which renders the planned laugh: glottal pulses with jitter and
 * shimmer, formants per phone, aspiration and nareal noise, click and plosive bursts. Amplitudes
 * follow the respiratory drive (respiration.ts), so the energy an analysis extracts is the pulse
 * pressure, and louder bouts were given higher F0 in the plan.
 */
import type { Rng } from '../../core/prng.ts';
import { type RenderedVoice, renderVoice, type VoiceScore } from '../../voice/render-voice.ts';
import {
  DEFAULT_FORMANTS,
  DEFAULT_VOICE,
  type FormantSet,
  type SoundClassLevels,
  type Voice,
  withVoice,
} from '../../voice/voice.ts';
import type { LaughPlan } from './laugh-structure.ts';
import type { RespiratoryDrive } from './respiration.ts';
import type { VoiceStyle } from './subjects.ts';

export type { FormantSet };
export { isVoicedPhone } from '../../voice/voice.ts';

export interface SynthParams extends SoundClassLevels {
  sampleRate: number;
  /** Linear output gain and the microphone noise floor (dBFS rms). */
  outputGain: number;
  noiseFloorDb: number;
  /** Smoothing time constants of amplitude and formant controls (s). */
  ampSmoothingS: number;
  formantSmoothingS: number;
  formants: Record<string, FormantSet>;
  /** F4, F5 and their bandwidths (Hz), fixed. */
  upperFormants: [number, number, number, number];
}

export const DEFAULT_SYNTH: SynthParams = {
  sampleRate: 44100,
  dynamicRangeDb: 30,
  aspirationDb: 6,
  inhaleDb: 2,
  narealDb: 0,
  nasalDb: -8,
  clickDb: -4,
  plosiveDb: -6,
  outputGain: 0.16,
  noiseFloorDb: -70,
  ampSmoothingS: 0.004,
  formantSmoothingS: 0.012,
  formants: DEFAULT_FORMANTS,
  upperFormants: [3400, 4200, 250, 300],
};

/** A subject style's pitch range and glottal source, as the parts of a library Voice. */
export function styleSource(style: VoiceStyle): Pick<Voice, 'pitch' | 'source'> {
  // The planned F0 spans about +-(loudness rise / 2 + 2 bout sd) semitones around the median.
  const spread = style.f0LoudnessSemitones / 2 + 2 * style.f0BoutSdSemitones;
  return {
    pitch: {
      lowHz: style.f0MedianHz * 2 ** (-spread / 12),
      medianHz: style.f0MedianHz,
      highHz: style.f0MedianHz * 2 ** (spread / 12),
    },
    source: {
      openQuotient: style.openQuotient,
      jitter: style.jitter,
      shimmer: style.shimmer,
      breathiness: style.breathiness,
    },
  };
}

/** The simulator's voice: its synthesis settings and a subject's source, as a library Voice. */
export function simulatorVoice(
  style: VoiceStyle,
  params: SynthParams = DEFAULT_SYNTH,
  name = 'simulated',
): Voice {
  return withVoice(DEFAULT_VOICE, {
    name,
    ...styleSource(style),
    tract: {
      formantScale: style.formantScale,
      formants: params.formants,
      upperFormants: params.upperFormants,
      smoothingS: params.formantSmoothingS,
    },
    levels: {
      dynamicRangeDb: params.dynamicRangeDb,
      aspirationDb: params.aspirationDb,
      inhaleDb: params.inhaleDb,
      narealDb: params.narealDb,
      nasalDb: params.nasalDb,
      clickDb: params.clickDb,
      plosiveDb: params.plosiveDb,
      smoothingS: params.ampSmoothingS,
    },
    recording: {
      sampleRate: params.sampleRate,
      outputGain: params.outputGain,
      noiseFloorDb: params.noiseFloorDb,
    },
  });
}

/** The planned laugh as a voice score: its phones, the amplitude following the expiratory drive. */
export function planScore(plan: LaughPlan, drive: RespiratoryDrive): VoiceScore {
  return { duration: plan.duration, phones: plan.phones, drive: { rate: drive.rate, exhale: drive.exhale } };
}

/** The planned laugh rendered by the library voice (src/voice), its amplitude following the drive. */
export function synthesizeVoice(
  plan: LaughPlan,
  drive: RespiratoryDrive,
  style: VoiceStyle,
  rng: Rng,
  params: SynthParams = DEFAULT_SYNTH,
  voice: Voice = simulatorVoice(style, params),
): RenderedVoice {
  return renderVoice(planScore(plan, drive), voice, rng);
}

/** The laughter voice: a source-filter renderer of phone scores and its voice parameters. */
export {
  DEFAULT_CONTROL_RATE,
  type RenderedVoice,
  renderVoice,
  type ScorePhone,
  type VoiceScore,
} from './render-voice.ts';
export {
  type BurstShape,
  DEFAULT_FORMANTS,
  DEFAULT_VOICE,
  type FormantSet,
  formantScaleOfTractLength,
  isVoicedPhone,
  type NoiseResonance,
  REFERENCE_TRACT_CM,
  VOICED_PHONES,
  type Voice,
  type VoiceChange,
  withVoice,
} from './voice.ts';

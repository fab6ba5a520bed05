/**
 * The three simulated subjects and their laughing styles. Every number here is a plausible
 * choice near the figures of ../shared/laughter-facts.md (pitch, pulse rate, phone shares); the
 * motion figures have no published value (laughter-facts.md, "Motion"), so they are documented
 * choices, all written to corpus.json and overridable.
 */
import type { Phone } from '../../core/phonemes.ts';

/** Sound style of one subject. */
export interface VoiceStyle {
  /** Median F0 of a medium-loudness bout (Hz); Bachorowski et al. 2001 recall ~282 (m) / 421 (f). */
  f0MedianHz: number;
  /** F0 rise from the quietest to the loudest bout, semitones ("louder bouts have higher F0"). */
  f0LoudnessSemitones: number;
  /** Declination across a bout, semitones (first syllable to last). */
  f0DeclinationSemitones: number;
  /** Random per-bout F0 offset sd, semitones. */
  f0BoutSdSemitones: number;
  /** Random per-syllable F0 offset sd, semitones. */
  f0SyllableSdSemitones: number;
  /** Period-to-period jitter (relative sd) and amplitude shimmer (relative sd). */
  jitter: number;
  shimmer: number;
  /** Formant scale of the vocal tract (1 = adult male-ish table, >1 = shorter tract). */
  formantScale: number;
  /** Relative weights of the laugh vowels. */
  vowelWeights: Partial<Record<Phone, number>>;
  /** Glottal open quotient (Rosenberg), breathier = larger. */
  openQuotient: number;
  /** Aspiration noise mixed into voicing (breathiness, linear ratio). */
  breathiness: number;
}

/** Laugh-structure style: bouts, syllables, pauses. */
export interface RhythmStyle {
  /** Median syllable (pulse) rate in a bout, Hz; laughter-facts.md: 4.3-5.6 Hz measured. */
  pulseRateHz: number;
  /** Per-bout sd of the pulse rate, Hz. */
  pulseRateSdHz: number;
  /** Median syllables per bout (Bachorowski: 3-5 calls per bout). */
  syllablesPerBout: number;
  /** Mean episode arousal in [0, 1] (Beta mean) and its concentration. */
  arousalMean: number;
  arousalConcentration: number;
  /** Loudness above which a phone is labelled `high`. */
  highThreshold: number;
}

/** Motion style: torso and head dynamics (degrees, Hz, seconds). */
export interface MotionStyle {
  /** Global gain on every motion amplitude. */
  amplitude: number;
  /** Torso natural frequency (Hz) and damping ratio of the spring-damper. Mancini 2012: 1.27-3.66 Hz. */
  torsoFreqHz: number;
  torsoDamping: number;
  /** Forward torso jolt per unit exhalation pulse (deg). */
  torsoJoltDeg: number;
  /** Backward lift per unit inhalation flow (deg). */
  torsoInhaleLiftDeg: number;
  /** Backward lean at full loudness (deg): "the whole body is often thrown backward". */
  torsoLeanBackDeg: number;
  /** Sideways rock per pulse (deg) and twist per pulse (deg). */
  torsoRollJoltDeg: number;
  torsoYawJoltDeg: number;
  /** Head natural frequency (Hz), damping of the neck spring-damper. */
  headFreqHz: number;
  headDamping: number;
  /** Lag (s) and gain of the head following the torso (head relative angle follows torso deviation). */
  headLagS: number;
  headCouplingGain: number;
  /** Own head nod per pulse (deg) and its lag after the pulse (s). */
  headNodDeg: number;
  headNodLagS: number;
  /** Head tilt back at full loudness during forced exhalation (deg). */
  headTiltBackDeg: number;
  /** Saccadic trembling: step size sd (deg) and mean interval (s). */
  saccadeDeg: number;
  saccadeIntervalS: number;
  /** Slow sway sd (deg) and its time constant (s). */
  swayDeg: number;
  swayTimeS: number;
  /** Head gaze shifts (yaw) sd (deg) and mean interval (s). */
  gazeShiftDeg: number;
  gazeIntervalS: number;
}

export interface SubjectStyle {
  id: string;
  /** Number of episodes in the default corpus (paper: 205 for two subjects, 54 for the third). */
  episodes: number;
  description: string;
  voice: VoiceStyle;
  rhythm: RhythmStyle;
  motion: MotionStyle;
}

const baseMotion: MotionStyle = {
  amplitude: 1,
  torsoFreqHz: 2.8,
  torsoDamping: 0.4,
  torsoJoltDeg: 7,
  torsoInhaleLiftDeg: 2.5,
  torsoLeanBackDeg: 9,
  torsoRollJoltDeg: 2,
  torsoYawJoltDeg: 1.2,
  headFreqHz: 3.6,
  headDamping: 0.38,
  headLagS: 0.06,
  headCouplingGain: 0.7,
  headNodDeg: 3,
  headNodLagS: 0.05,
  headTiltBackDeg: 8,
  saccadeDeg: 0.5,
  saccadeIntervalS: 0.18,
  swayDeg: 1.2,
  swayTimeS: 1.5,
  gazeShiftDeg: 2.5,
  gazeIntervalS: 2.5,
};

export const DEFAULT_SUBJECTS: readonly SubjectStyle[] = [
  {
    id: 's1',
    episodes: 103,
    description: 'low voice, slower pulses (4.6 Hz), moderate motion, head tightly coupled to the torso',
    voice: {
      f0MedianHz: 255,
      f0LoudnessSemitones: 9,
      f0DeclinationSemitones: 3,
      f0BoutSdSemitones: 2.4,
      f0SyllableSdSemitones: 0.8,
      jitter: 0.012,
      shimmer: 0.06,
      formantScale: 1.0,
      vowelWeights: { a: 0.45, ic: 0.2, e: 0.2, o: 0.15 },
      openQuotient: 0.55,
      breathiness: 0.06,
    },
    rhythm: {
      pulseRateHz: 4.6,
      pulseRateSdHz: 0.25,
      syllablesPerBout: 4,
      arousalMean: 0.5,
      arousalConcentration: 5,
      highThreshold: 0.45,
    },
    motion: { ...baseMotion, amplitude: 0.9, torsoFreqHz: 2.8, headLagS: 0.05, headCouplingGain: 0.85 },
  },
  {
    id: 's2',
    episodes: 102,
    description: 'high voice, fast pulses (5.2 Hz), smaller motion, strong head tilt-back',
    voice: {
      f0MedianHz: 430,
      f0LoudnessSemitones: 8,
      f0DeclinationSemitones: 4,
      f0BoutSdSemitones: 2.6,
      f0SyllableSdSemitones: 1,
      jitter: 0.01,
      shimmer: 0.05,
      formantScale: 1.15,
      vowelWeights: { ic: 0.4, e: 0.3, a: 0.25, o: 0.05 },
      openQuotient: 0.65,
      breathiness: 0.1,
    },
    rhythm: {
      pulseRateHz: 5.15,
      pulseRateSdHz: 0.25,
      syllablesPerBout: 5,
      arousalMean: 0.45,
      arousalConcentration: 4,
      highThreshold: 0.45,
    },
    motion: {
      ...baseMotion,
      amplitude: 0.75,
      torsoFreqHz: 3.2,
      headFreqHz: 4.2,
      headLagS: 0.07,
      headCouplingGain: 0.6,
      headTiltBackDeg: 11,
      headNodDeg: 2.4,
    },
  },
  {
    id: 's3',
    episodes: 54,
    description: 'mid voice, 4.9 Hz pulses, large motion, loose and slower head-torso coupling',
    voice: {
      f0MedianHz: 340,
      f0LoudnessSemitones: 10,
      f0DeclinationSemitones: 3.5,
      f0BoutSdSemitones: 2.8,
      f0SyllableSdSemitones: 1,
      jitter: 0.014,
      shimmer: 0.07,
      formantScale: 1.08,
      vowelWeights: { a: 0.4, e: 0.3, ic: 0.2, o: 0.1 },
      openQuotient: 0.6,
      breathiness: 0.08,
    },
    rhythm: {
      pulseRateHz: 4.9,
      pulseRateSdHz: 0.3,
      syllablesPerBout: 4.5,
      arousalMean: 0.55,
      arousalConcentration: 4,
      highThreshold: 0.45,
    },
    motion: {
      ...baseMotion,
      amplitude: 1.3,
      torsoFreqHz: 2.4,
      torsoDamping: 0.35,
      torsoLeanBackDeg: 12,
      headFreqHz: 3.2,
      headLagS: 0.1,
      headCouplingGain: 0.5,
      saccadeDeg: 0.7,
      swayDeg: 1.6,
    },
  },
];

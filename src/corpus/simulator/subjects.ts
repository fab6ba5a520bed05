/**
 * The three simulated subjects and their laughing styles. Every number here is a plausible
 * choice near the figures of ../shared/laughter-facts.md (pitch, pulse rate, phone shares); the
 * motion figures have no published value (laughter-facts.md, "Motion"), so they are documented
 * choices, all written to corpus.json and overridable (styles.ts, --params). The motion styles
 * (torso pitch 3-6 Hz peak to peak per bout of 3+ syllables, median, seed 1):
 * s1 a strong shaker (~3 deg, loud bouts 5-8), s2 a stiff one (~0.5 deg, little sway, the head
 * tilts back instead), s3 (held out) a swayer whose shake lies between theirs (~1.8 deg) with the
 * most 1.3-3.7 Hz body movement; s1 and s3 lean back 10-18 deg in intense laughs.
 * `npm run corpus` prints the measured figures per subject.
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

/** Motion style: torso and head dynamics (degrees, Hz, seconds); see motion-sim.ts for the equations. */
export interface MotionStyle {
  /** Global gain on every motion amplitude. */
  amplitude: number;
  /** Shake mode of the torso: natural frequency (Hz, near the ~5 Hz pulse rate), damping ratio. */
  shakeFreqHz: number;
  shakeDamping: number;
  /** Forward torso jolt per unit exhalation pulse (deg): the pulse-locked shake. */
  shakeDeg: number;
  /** Sideways rock and twist per unit pulse (deg, times a per-bout side factor). */
  torsoRollShakeDeg: number;
  torsoYawShakeDeg: number;
  /** Body mode of the torso: natural frequency (Hz; Mancini 2012: 1.27-3.66 Hz) and damping ratio. */
  bodyFreqHz: number;
  bodyDamping: number;
  /** Effort-weighted random forcing of the body mode (deg): the swaying. */
  rockDeg: number;
  /** Backward lift per unit inhalation flow (deg). */
  torsoInhaleLiftDeg: number;
  /** Backward lean at full effort (deg): "the whole body is often thrown backward". */
  torsoLeanBackDeg: number;
  /** Head natural frequency (Hz), damping of the neck spring-damper. */
  headFreqHz: number;
  headDamping: number;
  /** Lag (s) of the head after the torso, and its gains on the torso's shake and body modes
   * (positive: carried along; negative: counter-rotating, gaze stabilisation). */
  headLagS: number;
  headShakeCoupling: number;
  headBodyCoupling: number;
  /** Own head nod per pulse (deg; negative rocks the head back) and its lag after the pulse (s). */
  headNodDeg: number;
  headNodLagS: number;
  /** Head tilt back at full effort during forced exhalation (deg). */
  headTiltBackDeg: number;
  /** The head's own trembling: effort-weighted random forcing of the neck spring (deg). */
  headJitterDeg: number;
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
  shakeFreqHz: 4.8,
  shakeDamping: 0.3,
  shakeDeg: 4,
  torsoRollShakeDeg: 1.2,
  torsoYawShakeDeg: 0.8,
  bodyFreqHz: 2.4,
  bodyDamping: 0.3,
  rockDeg: 1.5,
  torsoInhaleLiftDeg: 2.5,
  torsoLeanBackDeg: 14,
  headFreqHz: 7,
  headDamping: 0.6,
  headLagS: 0.04,
  headShakeCoupling: 0.6,
  headBodyCoupling: 0.45,
  headNodDeg: 1.5,
  headNodLagS: 0.04,
  headTiltBackDeg: 4,
  headJitterDeg: 2,
  saccadeDeg: 0.4,
  saccadeIntervalS: 0.18,
  swayDeg: 1,
  swayTimeS: 1.5,
  gazeShiftDeg: 2.5,
  gazeIntervalS: 2.5,
};

export const DEFAULT_SUBJECTS: readonly SubjectStyle[] = [
  {
    id: 's1',
    episodes: 103,
    description:
      'low voice, slower pulses (4.6 Hz); the strong shaker: large pulse-locked torso shake, head closely coupled',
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
    // The strong shaker: a large, lightly damped pulse-locked shake, head carried along closely.
    motion: {
      ...baseMotion,
      shakeDeg: 9,
      shakeDamping: 0.25,
      bodyFreqHz: 2.6,
      rockDeg: 1,
      torsoLeanBackDeg: 16,
      headLagS: 0.03,
      headShakeCoupling: 0.45,
      headNodDeg: 1,
      headNodLagS: 0.09,
      saccadeDeg: 0.6,
    },
  },
  {
    id: 's2',
    episodes: 102,
    description:
      'high voice, fast pulses (5.2 Hz); the stiff one: small shake, little sway or lean, strong head tilt-back',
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
    // The stiff one: a small, damped shake, little sway and lean; the head does the tilting back.
    motion: {
      ...baseMotion,
      shakeFreqHz: 5.6,
      shakeDamping: 0.45,
      shakeDeg: 3,
      bodyFreqHz: 3.2,
      bodyDamping: 0.5,
      rockDeg: 0.4,
      torsoLeanBackDeg: 5,
      torsoInhaleLiftDeg: 1.2,
      swayDeg: 0.5,
      headLagS: 0.05,
      headShakeCoupling: 0.5,
      headTiltBackDeg: 13,
      headNodDeg: 1.2,
      headJitterDeg: 1,
    },
  },
  {
    id: 's3',
    episodes: 54,
    description:
      'mid voice, 4.9 Hz pulses; the swayer: medium shake, large slow 1.3-3.7 Hz body movement, deep lean',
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
    // The swayer: a medium shake (between s1's and s2's), a loose slow body mode that rings at
    // ~1.9 Hz, a deep lean, and a looser, later head.
    motion: {
      ...baseMotion,
      shakeDeg: 4.5,
      bodyFreqHz: 1.9,
      bodyDamping: 0.18,
      rockDeg: 3,
      torsoLeanBackDeg: 17,
      swayDeg: 1.6,
      headLagS: 0.06,
      headShakeCoupling: 0.5,
      headBodyCoupling: 0.35,
      saccadeDeg: 0.6,
    },
  },
];

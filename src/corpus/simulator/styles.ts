/**
 * Named simulator styles: small, self-describing parameter overrides (deep-merged into the defaults
 * like a --params file, subjects by id) that make SIMULATED corpora in other regimes, so a method
 * chosen on one corpus can be checked on another it was not tuned on. The style id is stored in
 * corpus.json with all the merged parameters.
 */
import { defaultParams, mergeParams, type SimulatorParams, validateParams } from './params.ts';

export interface SimulatorStyle {
  id: string;
  description: string;
  /** Deep-merged into defaultParams (see params.ts mergeParams). */
  override: Record<string, unknown>;
  /**
   * What the style is meant to produce, as measured by motion-stats.ts (and checked by the tests on
   * a few episodes): per subject, the torso-pitch 3-6 Hz rms inside bouts (deg; a sinusoid of p deg
   * peak to peak has rms p / 2.83), and the sign of the head~torso pitch velocity correlation.
   */
  expected: { shakeRmsDeg: Record<string, [number, number]>; headTorsoSign: 1 | -1 };
}

/** Head counter-rotating against the torso (gaze stabilisation), for every subject of `alt`. */
const counterRotatingHead = {
  headFreqHz: 8,
  headDamping: 0.7,
  headLagS: 0.02,
  headShakeCoupling: -0.7,
  headBodyCoupling: -0.5,
  headNodDeg: -1,
  headNodLagS: 0.03,
  headTiltBackDeg: 2,
};

export const STYLES: readonly SimulatorStyle[] = [
  {
    id: 'default',
    description:
      's1 the strong shaker, s2 the stiff one, s3 (held out) the swayer with a shake between theirs; ' +
      'head carried along with the torso (positive head-torso velocity correlation)',
    override: {},
    expected: { shakeRmsDeg: { s1: [0.8, 1.8], s2: [0.12, 0.45], s3: [0.45, 1] }, headTorsoSign: 1 },
  },
  {
    id: 'alt',
    description:
      'a second regime: wider pulse-rate range (s1 slower, s2 faster), head counter-rotating against ' +
      'the torso (negative head-torso velocity correlation), longer muscle delay, shake modes tuned ' +
      'off the pulse rate, every subject leaning with the torso (the stiff one too) rather than ' +
      'tilting the head, and s2 the strong shaker, s1 the stiff one, s3 between',
    override: {
      structure: { minRateHz: 3.5, maxRateHz: 6.2 },
      motion: { muscleDelayS: 0.05, shakeHoldTimeS: 0.4 },
      subjects: [
        {
          id: 's1',
          rhythm: { pulseRateHz: 3.9 },
          motion: {
            ...counterRotatingHead,
            shakeFreqHz: 6,
            shakeDamping: 0.5,
            shakeDeg: 2.5,
            bodyFreqHz: 3.4,
            bodyDamping: 0.55,
            rockDeg: 0.5,
            torsoLeanBackDeg: 16,
            headTiltBackDeg: 5,
            headJitterDeg: 1,
            swayDeg: 0.5,
          },
        },
        {
          id: 's2',
          rhythm: { pulseRateHz: 5.5 },
          motion: {
            ...counterRotatingHead,
            shakeFreqHz: 5,
            shakeDamping: 0.3,
            shakeDeg: 14,
            headJitterDeg: 4,
            bodyFreqHz: 2,
            bodyDamping: 0.3,
            rockDeg: 1.5,
            torsoLeanBackDeg: 14,
          },
        },
        {
          id: 's3',
          rhythm: { pulseRateHz: 4.4 },
          motion: {
            ...counterRotatingHead,
            shakeFreqHz: 4.6,
            shakeDeg: 4.5,
            bodyFreqHz: 1.5,
            bodyDamping: 0.2,
            rockDeg: 2.5,
            torsoLeanBackDeg: 15,
          },
        },
      ],
    },
    expected: { shakeRmsDeg: { s1: [0.12, 0.45], s2: [0.9, 2], s3: [0.45, 1] }, headTorsoSign: -1 },
  },
  {
    id: 'mid',
    description:
      'a third regime where the held-out subject lies between the training subjects on every axis: ' +
      's1 a shaker and nodder with more body rocking (4.5 Hz pulses), s2 a lighter, faster shaker ' +
      '(5.3 Hz) who tilts the head back, s3 (held out) between them in shake, rocking, nod and lean',
    override: {
      subjects: [
        {
          id: 's1',
          rhythm: { pulseRateHz: 4.5 },
          motion: {
            shakeDeg: 7,
            shakeFreqHz: 4.6,
            rockDeg: 2,
            bodyFreqHz: 2.2,
            headNodDeg: 2.5,
            headShakeCoupling: 0.4,
            headTiltBackDeg: 6,
            torsoLeanBackDeg: 14,
            swayDeg: 1.2,
          },
        },
        {
          id: 's2',
          rhythm: { pulseRateHz: 5.3 },
          motion: {
            shakeDeg: 4,
            shakeFreqHz: 5.4,
            rockDeg: 1,
            bodyFreqHz: 3,
            headNodDeg: 0.5,
            headShakeCoupling: 0.8,
            headTiltBackDeg: 12,
            torsoLeanBackDeg: 8,
            swayDeg: 0.8,
          },
        },
        {
          id: 's3',
          rhythm: { pulseRateHz: 4.9 },
          motion: {
            shakeDeg: 5.5,
            shakeFreqHz: 5,
            rockDeg: 1.5,
            bodyFreqHz: 2.6,
            headNodDeg: 1.5,
            headShakeCoupling: 0.6,
            headTiltBackDeg: 8,
            torsoLeanBackDeg: 12,
            swayDeg: 1,
          },
        },
      ],
    },
    expected: { shakeRmsDeg: { s1: [0.7, 1.6], s2: [0.15, 0.6], s3: [0.5, 1.2] }, headTorsoSign: 1 },
  },
];

function styleOf(id: string): SimulatorStyle {
  const s = STYLES.find((x) => x.id === id);
  if (!s) throw new RangeError(`unknown style "${id}" (known: ${STYLES.map((x) => x.id).join(', ')})`);
  return s;
}

/** The parameters of a named style, validated. */
export function styleParams(id: string, seed = 1): SimulatorParams {
  const params = mergeParams(defaultParams(seed), styleOf(id).override);
  params.style = id;
  validateParams(params, `style ${id}`);
  return params;
}

/**
 * The pitch range laughmotion analyses laughter with, offline (features.ts) and live (streaming.ts)
 * alike, in training and at run time. Praat's default ceiling (600 Hz) is a speech setting: laughter
 * F0 averages about 280 Hz (men) and 420 Hz (women) with peaks far above that (Bachorowski et al.
 * 2001; laughter-facts.md), and with 600 Hz the high calls of a bout read as unvoiced. Above about
 * 1 kHz the calls are mostly squeals and noise where the autocorrelation method makes octave errors,
 * so the ceiling is 1000 Hz. The floor stays at Praat's 75 Hz (it sets the 40 ms analysis window).
 */
export const LAUGH_PITCH_FLOOR = 75;
export const LAUGH_PITCH_CEILING = 1000;
export const LAUGH_PITCH_RANGE = {
  pitchFloor: LAUGH_PITCH_FLOOR,
  pitchCeiling: LAUGH_PITCH_CEILING,
} as const;

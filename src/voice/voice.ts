/**
 * A laughter voice as one JSON-serialisable parameters object: what the source-filter renderer
 * (render-voice.ts) needs to turn a phone score into audio. A voice is the speaker (pitch range,
 * glottal source, vocal-tract length and formants, breathiness), the way noise is shaped
 * (aspiration, nareal friction, bursts) and the recording chain (sample rate, gain, band limit,
 * noise floor). The default is the simulated corpus' voice table (src/corpus/simulator).
 */
import type { Phone } from '../core/phonemes.ts';

/** F1 F2 F3 (Hz) and B1 B2 B3 (Hz) of an adult male-ish tract; scaled by `tract.formantScale`. */
export type FormantSet = [number, number, number, number, number, number];

/**
 * Vocal-tract length of the unscaled formant table (cm). A tract of length L has its formants at
 * REFERENCE_TRACT_CM / L times the table's (uniform-tube resonances scale as 1/L: Fant 1960).
 */
export const REFERENCE_TRACT_CM = 17.5;

/** `tract.formantScale` of a vocal tract of the given length (cm). */
export const formantScaleOfTractLength = (lengthCm: number): number => REFERENCE_TRACT_CM / lengthCm;

/** The phones rendered with voicing (glottal pulses). */
export const VOICED_PHONES: ReadonlySet<Phone> = new Set(['a', 'e', 'ic', 'o', 'grunt', 'cackle', 'nasal']);
export const isVoicedPhone = (p: Phone): boolean => VOICED_PHONES.has(p);

/** A resonance of a noise branch: centre (Hz), bandwidth (Hz), linear gain. */
export interface NoiseResonance {
  freqHz: number;
  bandwidthHz: number;
  gain: number;
}

/** A decaying noise burst through one resonator (clicks, plosive releases). */
export interface BurstShape {
  /** Where the burst starts: `offsetS` after the phone's start plus `atShare` of its duration. */
  offsetS: number;
  atShare: number;
  decayS: number;
  /** Resonator centre (Hz, scaled by the tract's formantScale) and bandwidth (Hz). */
  freqHz: number;
  bandwidthHz: number;
}

/** How loud each sound class is (the voice's levels and the simulator's synthesis parameters). */
export interface SoundClassLevels {
  /** Phone loudness 0..1 maps to -dynamicRangeDb..0 dB. */
  dynamicRangeDb: number;
  /** Level of each sound class relative to a vowel of the same loudness (dB). */
  aspirationDb: number;
  inhaleDb: number;
  narealDb: number;
  nasalDb: number;
  clickDb: number;
  plosiveDb: number;
}

export interface Voice {
  /** Free text (e.g. "simulated s1", or a family member's name). */
  name: string;
  /**
   * Pitch range of the speaker (Hz): read by planners that make the F0 contour; the renderer
   * itself takes F0 from the score. Bachorowski et al. 2001: laugh F0 ~282 (m) / 421 (f) Hz mean.
   */
  pitch: { lowHz: number; medianHz: number; highHz: number };
  source: {
    /** Glottal open quotient (Rosenberg 1971), breathier = larger; 70% opening, 30% closing. */
    openQuotient: number;
    /** Period-to-period jitter and shimmer (relative sd, redrawn each glottal period). */
    jitter: number;
    shimmer: number;
    /** Aspiration noise mixed into voicing (linear ratio; 0.3 of it in the closed phase). */
    breathiness: number;
  };
  tract: {
    /** Formant scale: 1 = the table, >1 = shorter tract (formantScaleOfTractLength). */
    formantScale: number;
    /** [F1 F2 F3 B1 B2 B3] per voiced phone and for `inhale`; `a` is also the fallback. */
    formants: Record<string, FormantSet>;
    /** F4, F5 and their bandwidths (Hz), fixed through the laugh (F4, F5 scaled). */
    upperFormants: [number, number, number, number];
    /** Formant bandwidths widen by this factor during `fricative` (an open glottis damps the tract). */
    fricativeBandwidthScale: number;
    /** One-pole smoothing time constant of the formant tracks (s). */
    smoothingS: number;
  };
  levels: SoundClassLevels & {
    /** One-pole smoothing time constant of the source amplitudes (s). */
    smoothingS: number;
  };
  frication: {
    /** First-difference pre-emphasis of the white noise, y = x[n] - k x[n-1] (0 = white). */
    preEmphasis: number;
    /** The nareal (`ne`) branch: parallel resonators on the noise, not through the vocal tract. */
    nareal: NoiseResonance[];
  };
  bursts: {
    click: BurstShape;
    plosive: BurstShape;
    /** Extra linear gain of every burst. */
    gain: number;
  };
  recording: {
    sampleRate: number;
    /** Linear gain from the source-filter output to the file's full scale 1. */
    outputGain: number;
    /** White noise of the microphone/preamp (dBFS rms). */
    noiseFloorDb: number;
    /** Soft clipping: |x| above the knee is squashed by tanh into knee + range. */
    softClipKnee: number;
    softClipRange: number;
    /** Optional band limit of the chain (2nd-order Butterworth high- and low-pass, Hz; 0 = none). */
    highPassHz: number;
    lowPassHz: number;
  };
}

/** The formant table of the simulated corpus (adult male-ish tract; Peterson & Barney 1952 ranges). */
export const DEFAULT_FORMANTS: Record<string, FormantSet> = {
  a: [750, 1250, 2550, 90, 110, 170],
  e: [480, 1850, 2550, 70, 100, 160],
  ic: [400, 1950, 2600, 60, 100, 170],
  o: [520, 900, 2450, 80, 90, 160],
  grunt: [520, 1450, 2400, 120, 150, 200],
  cackle: [820, 1450, 2700, 110, 140, 200],
  nasal: [270, 1050, 2250, 150, 280, 350],
  inhale: [420, 1800, 2700, 180, 250, 300],
};

/** The default voice: the simulated corpus' synthesis settings with subject s1's source. */
export const DEFAULT_VOICE: Voice = {
  name: 'default',
  pitch: { lowHz: 150, medianHz: 255, highHz: 500 },
  source: { openQuotient: 0.55, jitter: 0.012, shimmer: 0.06, breathiness: 0.06 },
  tract: {
    formantScale: 1,
    formants: DEFAULT_FORMANTS,
    upperFormants: [3400, 4200, 250, 300],
    fricativeBandwidthScale: 1.8,
    smoothingS: 0.012,
  },
  levels: {
    dynamicRangeDb: 30,
    aspirationDb: 6,
    inhaleDb: 2,
    narealDb: 0,
    nasalDb: -8,
    clickDb: -4,
    plosiveDb: -6,
    smoothingS: 0.004,
  },
  frication: {
    preEmphasis: 0.9,
    nareal: [
      { freqHz: 300, bandwidthHz: 200, gain: 0.6 },
      { freqHz: 2600, bandwidthHz: 1800, gain: 2.5 },
    ],
  },
  bursts: {
    click: { offsetS: 0.004, atShare: 0, decayS: 0.0008, freqHz: 2800, bandwidthHz: 900 },
    plosive: { offsetS: 0, atShare: 0.6, decayS: 0.003, freqHz: 1500, bandwidthHz: 1800 },
    gain: 4,
  },
  recording: {
    sampleRate: 44100,
    outputGain: 0.16,
    noiseFloorDb: -70,
    softClipKnee: 0.9,
    softClipRange: 0.1,
    highPassHz: 0,
    lowPassHz: 0,
  },
};

/** Deep-enough copy of a voice with parts replaced (each part is merged one level deep). */
export function withVoice(base: Voice, change: VoiceChange): Voice {
  return {
    name: change.name ?? base.name,
    pitch: { ...base.pitch, ...change.pitch },
    source: { ...base.source, ...change.source },
    tract: { ...base.tract, ...change.tract },
    levels: { ...base.levels, ...change.levels },
    frication: { ...base.frication, ...change.frication },
    bursts: { ...base.bursts, ...change.bursts },
    recording: { ...base.recording, ...change.recording },
  };
}

export type VoiceChange = { name?: string } & {
  [K in Exclude<keyof Voice, 'name'>]?: Partial<Voice[K]>;
};

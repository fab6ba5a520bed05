/**
 * Voice families for transcription training data: each family is a distribution over voices
 * (vocal-tract length, the speaker's own vowel realisations, glottal source, breathiness, noise
 * spectra, recording chain), and every episode draws its own member. The laugh structure (rhythm,
 * arousal, phone sequence) comes from the default subjects in turn, the pitch and vowel mix from
 * the member, so the phone labels stay the simulator's and only the voice changes.
 *
 * Ranges: laugh F0 ~282 (m) / 421 (f) Hz mean with peaks far higher (Bachorowski et al. 2001);
 * vocal-tract length about 17-18 cm in adult men, 14-15 cm in women, 10-13 cm in children
 * (Fitch & Giedd 1999); jitter and shimmer of a few percent (a few times that in hoarse voices).
 */
import { FormatError } from '../../core/errors.ts';
import type { Phone } from '../../core/phonemes.ts';
import type { Rng } from '../../core/prng.ts';
import {
  DEFAULT_VOICE,
  type FormantSet,
  formantScaleOfTractLength,
  type Voice,
  withVoice,
} from '../../voice/voice.ts';
import type { LaughPlan } from './laugh-structure.ts';
import type { RespiratoryDrive } from './respiration.ts';
import type { SpectralTraits } from '../../voice/render-spectral.ts';
import type { SubjectStyle, VoiceStyle } from './subjects.ts';
import { styleSource } from './voice-synth.ts';

type Range = [number, number];

export interface VoiceFamily {
  id: string;
  description: string;
  tractCm: Range;
  f0MedianHz: Range;
  /** Relative sd of each formant of each phone, drawn once per speaker (their own vowels). */
  formantSpread: number;
  bandwidthScale: Range;
  openQuotient: Range;
  breathiness: Range;
  jitter: Range;
  shimmer: Range;
  /** dB added to the aspiration (h) and to the nareal level; the inhalation follows the first. */
  aspirationDb: Range;
  narealDb: Range;
  preEmphasis: Range;
  /** Formant bandwidth factor during h (an open glottis damps the tract; 1 = the vowel's own). */
  fricativeBandwidthScale: Range;
  /**
   * Per speaker: the chance that a glottal gap between two pulses of a bout is breathed out
   * (audible exhalation, labelled `fricative` and joined to the next syllable's h, as AVLC's
   * transcribers label the breath between pulses) instead of silent, and the level of that breath
   * relative to the h of the same loudness (dB).
   */
  pBreathGap: Range;
  breathGapDb: Range;
  /**
   * How central the speaker's `a` is: 0 = the table's [a], 1 = schwa (the inventory's `a` covers
   * [a] and the central vowels; laugh vowels are mostly central: Bachorowski et al. 2001).
   */
  centralA: Range;
  /** Multiplier range of the nareal and burst resonance frequencies. */
  noiseSpectrumScale: Range;
  /** The family's own ranges in the breath variant (withBreath), over BREATH_VARIANT's. */
  breath?: Partial<BreathRanges>;
  /**
   * How its members are voiced: the source-filter cascade (render-voice.ts, the default) or, with
   * SPECTRAL_TRAIT_RANGES drawn per speaker, spectral modelling synthesis (render-spectral.ts).
   */
  renderer?: 'cascade' | 'spectral';
  sampleRates: number[];
  /** Probability and range of a band limit of the recording chain (Hz). */
  pHighPass: number;
  highPassHz: Range;
  pLowPass: number;
  lowPassHz: Range;
  noiseFloorDb: Range;
  outputGain: Range;
}

const common = {
  formantSpread: 0.08,
  bandwidthScale: [0.8, 1.5] as Range,
  jitter: [0.006, 0.025] as Range,
  shimmer: [0.03, 0.1] as Range,
  aspirationDb: [-8, 4] as Range,
  narealDb: [-6, 4] as Range,
  preEmphasis: [0.5, 0.97] as Range,
  fricativeBandwidthScale: [1.4, 2.4] as Range,
  // Off unless the breath variant is asked for (withBreath).
  pBreathGap: [0, 0] as Range,
  breathGapDb: [0, 0] as Range,
  centralA: [0, 0] as Range,
  noiseSpectrumScale: [0.8, 1.25] as Range,
  sampleRates: [16000, 22050, 44100, 48000],
  pHighPass: 0.3,
  highPassHz: [60, 250] as Range,
  pLowPass: 0.3,
  lowPassHz: [3500, 7500] as Range,
  noiseFloorDb: [-75, -48] as Range,
  outputGain: [0.06, 0.3] as Range,
};

/** The families; the last one (`hoarse`) is held out of training by default. */
export const VOICE_FAMILIES: readonly VoiceFamily[] = [
  {
    id: 'men',
    description: 'adult men: long tract, low pitch',
    ...common,
    tractCm: [16.5, 19.5],
    f0MedianHz: [170, 330],
    openQuotient: [0.45, 0.65],
    breathiness: [0.02, 0.1],
  },
  {
    id: 'women',
    description: 'adult women: shorter tract, higher pitch, breathier',
    ...common,
    tractCm: [13.8, 16.5],
    f0MedianHz: [300, 500],
    openQuotient: [0.55, 0.75],
    breathiness: [0.05, 0.18],
  },
  {
    id: 'children',
    description: 'children: short tract, high pitch',
    ...common,
    tractCm: [10.5, 13.8],
    f0MedianHz: [380, 650],
    openQuotient: [0.55, 0.75],
    breathiness: [0.04, 0.15],
  },
  {
    id: 'breathy',
    description: 'breathy laughers of any build: wide-open glottis, strong aspiration, lax vowels',
    ...common,
    formantSpread: 0.12,
    tractCm: [13.5, 19],
    f0MedianHz: [200, 480],
    openQuotient: [0.7, 0.9],
    breathiness: [0.18, 0.4],
    aspirationDb: [-2, 8],
    breath: { pBreathGap: [0.2, 0.8], breathGapDb: [-12, 0] },
  },
  {
    id: 'hoarse',
    description:
      'hoarse voices through a narrow channel: rough source (high jitter/shimmer), own vowels, mostly 16 kHz band-limited recordings',
    ...common,
    formantSpread: 0.14,
    bandwidthScale: [1.2, 2],
    tractCm: [14.5, 18.5],
    f0MedianHz: [220, 450],
    openQuotient: [0.5, 0.7],
    breathiness: [0.06, 0.2],
    jitter: [0.025, 0.05],
    shimmer: [0.1, 0.18],
    sampleRates: [16000, 16000, 22050],
    pHighPass: 0.6,
    highPassHz: [150, 350],
    pLowPass: 0.7,
    lowPassHz: [3300, 5000],
    noiseFloorDb: [-60, -45],
  },
];

export const HELD_OUT_FAMILY = 'hoarse';

type BreathRanges = Pick<
  VoiceFamily,
  'preEmphasis' | 'fricativeBandwidthScale' | 'pBreathGap' | 'breathGapDb' | 'centralA'
>;

/**
 * The breath variant of the families (`npm run corpus:voices -- --breath`): breath between pulses,
 * central vowels in `a`, darker and narrower h spectra. Without it the families draw the voices of
 * the shipped phone model's training corpus, unchanged.
 */
export const BREATH_VARIANT: BreathRanges = {
  preEmphasis: [0.2, 0.97],
  fricativeBandwidthScale: [1, 2.4],
  pBreathGap: [0, 0.6],
  breathGapDb: [-18, -4],
  centralA: [0, 0.8],
};

export function withBreath(family: VoiceFamily): VoiceFamily {
  return { ...family, ...BREATH_VARIANT, ...family.breath };
}

/**
 * Per-speaker ranges of the spectral renderer's traits: harmonic roll-off from pressed (6 dB/oct) to
 * breathy (18), a first harmonic up to 14 dB stronger (lax or breathy phonation: H1-H2 of 0 to
 * 15 dB is common in breathy voices, Hillenbrand et al. 1994), the parallel formants' own levels,
 * and darker or brighter, wider or narrower h noise.
 */
export const SPECTRAL_TRAIT_RANGES: { [K in Exclude<keyof SpectralTraits, 'formantDb'>]: Range } & {
  formantDb: [Range, Range, Range];
} = {
  tiltDbPerOct: [6, 18],
  h1BoostDb: [0, 14],
  formantDb: [
    [-3, 3],
    [-14, 0],
    [-22, -4],
  ],
  noiseTiltDbPerOct: [-8, 4],
  noiseBandwidthScale: [1, 3],
  voicingDb: [-5, 5],
};

/** The suffix of a family rendered by spectral modelling synthesis (its subject id in a corpus). */
export const SPECTRAL_SUFFIX = '-sms';

/** The family voiced by the spectral renderer, as subject `<id>-sms`. */
export function withSpectral(family: VoiceFamily): VoiceFamily {
  return {
    ...family,
    id: `${family.id}${SPECTRAL_SUFFIX}`,
    description: `${family.description}; rendered by spectral modelling synthesis (harmonics + shaped noise)`,
    renderer: 'spectral',
  };
}

function drawSpectralTraits(rng: Rng): SpectralTraits {
  const r = SPECTRAL_TRAIT_RANGES;
  const u = (x: Range) => rng.uniform(x[0], x[1]);
  const f = r.formantDb;
  return {
    tiltDbPerOct: u(r.tiltDbPerOct),
    h1BoostDb: u(r.h1BoostDb),
    formantDb: [u(f[0]), u(f[1]), u(f[2])],
    noiseTiltDbPerOct: u(r.noiseTiltDbPerOct),
    noiseBandwidthScale: u(r.noiseBandwidthScale),
    voicingDb: u(r.voicingDb),
  };
}

export function familyById(id: string): VoiceFamily {
  const f = VOICE_FAMILIES.find((x) => x.id === id);
  if (!f)
    throw new FormatError('--families', id, `a voice family (${VOICE_FAMILIES.map((x) => x.id).join(', ')})`);
  return f;
}

export interface FamilyMember {
  family: string;
  /** What the planner reads (pitch, vowel mix) and the source the voice uses. */
  style: VoiceStyle;
  voice: Voice;
  tractCm: number;
  /** Chance that a glottal gap inside a bout is breathed (see VoiceFamily.pBreathGap). */
  pBreathGap: number;
  /** Level of that breath relative to the h (dB). */
  breathGapDb: number;
  /** The spectral renderer's traits when the family is rendered by it (withSpectral). */
  spectral?: SpectralTraits;
}

const VOWELS: Phone[] = ['a', 'e', 'ic', 'o'];

/** F1-F3 of a uniform 17.5 cm tube (c / 4L odd multiples: Fant 1960), the central vowel schwa. */
const SCHWA: [number, number, number] = [500, 1500, 2500];

/** One speaker of the family; `base` gives the F0 dynamics (semitone ranges) to keep. */
export function drawMember(family: VoiceFamily, base: VoiceStyle, rng: Rng): FamilyMember {
  const u = (r: Range) => rng.uniform(r[0], r[1]);
  const tractCm = u(family.tractCm);
  const formantScale = formantScaleOfTractLength(tractCm);
  const bw = u(family.bandwidthScale);
  // Traits added later draw from their own stream, so the earlier ones stay what they were.
  const extra = rng.fork('breath-and-central-a');
  const central = extra.uniform(family.centralA[0], family.centralA[1]);
  const pBreathGap = extra.uniform(family.pBreathGap[0], family.pBreathGap[1]);
  const breathGapDb = extra.uniform(family.breathGapDb[0], family.breathGapDb[1]);
  const formants: Record<string, FormantSet> = {};
  for (const [phone, f] of Object.entries(DEFAULT_VOICE.tract.formants)) {
    const centre = (k: number) => (phone === 'a' ? f[k] + central * (SCHWA[k] - f[k]) : f[k]);
    const fr = [0, 1, 2]
      .map((k) => centre(k) * Math.exp(rng.normal(0, family.formantSpread)))
      .sort((a, b) => a - b);
    // Keep the formants apart (a real tract's resonances do not merge).
    fr[1] = Math.max(fr[1], fr[0] + 200);
    fr[2] = Math.max(fr[2], fr[1] + 300);
    formants[phone] = [fr[0], fr[1], fr[2], f[3] * bw, f[4] * bw, f[5] * bw];
  }
  const weights: Partial<Record<Phone, number>> = {};
  // A random vowel mix (Dirichlet(1.5) through gamma-ish draws), every vowel present.
  let tot = 0;
  for (const v of VOWELS) {
    const w = -Math.log(Math.max(1e-9, rng.next())) - Math.log(Math.max(1e-9, rng.next())) + 0.15;
    weights[v] = w;
    tot += w;
  }
  for (const v of VOWELS) weights[v] = (weights[v] as number) / tot;
  const style: VoiceStyle = {
    ...base,
    f0MedianHz: u(family.f0MedianHz),
    jitter: u(family.jitter),
    shimmer: u(family.shimmer),
    formantScale,
    vowelWeights: weights,
    openQuotient: u(family.openQuotient),
    breathiness: u(family.breathiness),
  };
  const spectrum = u(family.noiseSpectrumScale);
  const asp = u(family.aspirationDb);
  const sampleRate = family.sampleRates[rng.int(family.sampleRates.length)];
  const d = DEFAULT_VOICE;
  const voice = withVoice(d, {
    name: `${family.id} member`,
    ...styleSource(style),
    tract: { formantScale, formants, fricativeBandwidthScale: u(family.fricativeBandwidthScale) },
    levels: {
      aspirationDb: d.levels.aspirationDb + asp,
      inhaleDb: d.levels.inhaleDb + asp,
      narealDb: d.levels.narealDb + u(family.narealDb),
      clickDb: d.levels.clickDb + rng.uniform(-4, 3),
      plosiveDb: d.levels.plosiveDb + rng.uniform(-4, 3),
      nasalDb: d.levels.nasalDb + rng.uniform(-3, 3),
    },
    frication: {
      preEmphasis: u(family.preEmphasis),
      nareal: d.frication.nareal.map((r) => ({
        freqHz: r.freqHz * spectrum,
        bandwidthHz: r.bandwidthHz * rng.uniform(0.7, 1.4),
        gain: r.gain * rng.uniform(0.6, 1.6),
      })),
    },
    bursts: {
      click: { ...d.bursts.click, freqHz: d.bursts.click.freqHz * spectrum },
      plosive: { ...d.bursts.plosive, freqHz: d.bursts.plosive.freqHz * rng.uniform(0.7, 1.4) },
    },
    recording: {
      sampleRate,
      outputGain: u(family.outputGain),
      noiseFloorDb: u(family.noiseFloorDb),
      highPassHz: rng.next() < family.pHighPass ? u(family.highPassHz) : 0,
      lowPassHz: rng.next() < family.pLowPass ? Math.min(u(family.lowPassHz), 0.45 * sampleRate) : 0,
    },
  });
  const spectral = family.renderer === 'spectral' ? drawSpectralTraits(rng.fork('spectral')) : undefined;
  return { family: family.id, style, voice, tractCm, pBreathGap, breathGapDb, spectral };
}

/**
 * The member's breathing between pulses: each glottal gap inside a bout (a silence between two
 * exhaled phones) is, with the member's pBreathGap, breathed out: relabelled `fricative` (exhaled,
 * at the previous phone's loudness) and given a floor in a copy of the expiratory drive, so the
 * renderer's h noise sounds through it at breathGapDb below the h and runs on into the next h.
 * The motion keeps the original plan and drive (breath does not move the body).
 */
export function breatheGaps(
  plan: LaughPlan,
  drive: RespiratoryDrive,
  member: FamilyMember,
  rng: Rng,
): { plan: LaughPlan; voiceDrive: RespiratoryDrive } {
  const phones = plan.phones.map((p) => ({ ...p }));
  const exhale = Float64Array.from(drive.exhale);
  const floor = 10 ** (member.breathGapDb / 20);
  const rate = drive.rate;
  const lift = (start: number, end: number, level: number) => {
    const i1 = Math.min(exhale.length - 1, Math.floor(end * rate));
    for (let i = Math.max(0, Math.ceil(start * rate)); i <= i1; i++) exhale[i] = Math.max(exhale[i], level);
  };
  for (let i = 1; i + 1 < phones.length; i++) {
    const [prev, gap, next] = [phones[i - 1], phones[i], phones[i + 1]];
    if (gap.label !== 'sil' || prev.label === 'sil' || prev.airflow !== 'exhale' || next.airflow !== 'exhale')
      continue;
    if (!(rng.next() < member.pBreathGap)) continue;
    const loudness = prev.loudness;
    phones[i] = { ...gap, label: 'fricative', airflow: 'exhale', loudness, f0: [0, 0, 0] };
    const level = floor * Math.max(loudness, 1e-3);
    lift(gap.start, gap.end, level);
    // The breath runs on into the next syllable's h (it is one exhalation).
    if (next.label === 'fricative') lift(next.start, next.end, level);
  }
  return { plan: { ...plan, phones }, voiceDrive: { ...drive, exhale } };
}

/** The subject whose laugh structure a family episode borrows: the default subjects in turn. */
export function familySubject(subjects: readonly SubjectStyle[], index: number): SubjectStyle {
  return subjects[index % subjects.length];
}

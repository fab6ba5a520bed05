/**
 * The plan of one laugh episode: bouts (exhalations) of syllables, separated by inhalations,
 * following the structure in ../shared/laughter-facts.md (Urbain et al. 2013; Provine;
 * Bachorowski et al. 2001). No state machine: every bout is drawn from physical quantities
 * (loudness, pulse rate, lung volume), and each phone keeps the loudness and airflow it was made
 * with, so the sound and the motion can be rendered from the same plan.
 */
import type { Intensity, Phone } from '../../core/phonemes.ts';
import type { PhoneSegment } from '../../core/types.ts';
import type { Rng } from '../../core/prng.ts';
import type { SubjectStyle } from './subjects.ts';

export type Airflow = 'exhale' | 'inhale' | 'none';

/** One raw phone of the plan (before merging runs of the same label). */
export interface PlannedPhone {
  label: Phone;
  start: number;
  end: number;
  /** Physical loudness in [0, 1] of what produced it (0 for silence). */
  loudness: number;
  airflow: Airflow;
  /** F0 at start, peak (middle) and end of a voiced phone, Hz; 0 when unvoiced. */
  f0: [number, number, number];
}

/** One expiratory pulse (a laugh syllable's burst of subglottal pressure), times in s. */
export interface Pulse {
  start: number;
  peak: number;
  end: number;
  /** Loudness of the pulse in [0, 1]. */
  amplitude: number;
  bout: number;
}

export interface Inhalation {
  start: number;
  end: number;
  /** Relative depth in [0, 1] (volume to restore). */
  depth: number;
}

export interface Bout {
  start: number;
  end: number;
  loudness: number;
  rateHz: number;
  syllables: number;
}

export interface LaughPlan {
  duration: number;
  /** Raw phones, contiguous from 0 to duration. */
  phones: PlannedPhone[];
  pulses: Pulse[];
  inhalations: Inhalation[];
  bouts: Bout[];
  arousal: number;
}

/** Probabilities and durations of the structure; shared by all subjects (corpus.json lists them). */
export interface StructureParams {
  /** Episode duration: 1 s + log-normal(median, logSd), clipped to [minS, maxS]. */
  durationMedianS: number;
  durationLogSd: number;
  durationMinS: number;
  durationMaxS: number;
  /** Syllable patterns. */
  pAspiration: number;
  pUnvoicedSyllable: number;
  pGlottalGap: number;
  /** Rare phones per syllable / bout. */
  pGrunt: number;
  pCackle: number;
  pNasalHum: number;
  pExhaledNe: number;
  pOnsetPlosive: number;
  pOnsetClick: number;
  pEndClick: number;
  pEndPlosive: number;
  /** Inhalation sound: noisy (fricative), nareal (ne), else quiet (sil). */
  pNoisyInhale: number;
  pNarealInhale: number;
  /** Pause between bouts (s, log-normal) and the chance of a long pause. */
  pauseMedianS: number;
  pLongPause: number;
  /** Slowing of the pulses along a bout (relative per syllable). */
  rallentando: number;
  minRateHz: number;
  maxRateHz: number;
}

export const DEFAULT_STRUCTURE: StructureParams = {
  durationMedianS: 2.6,
  durationLogSd: 0.85,
  durationMinS: 1,
  durationMaxS: 37,
  pAspiration: 0.82,
  pUnvoicedSyllable: 0.1,
  pGlottalGap: 0.45,
  pGrunt: 0.03,
  pCackle: 0.05,
  pNasalHum: 0.015,
  pExhaledNe: 0.012,
  pOnsetPlosive: 0.14,
  pOnsetClick: 0.14,
  pEndClick: 0.2,
  pEndPlosive: 0.1,
  pNoisyInhale: 0.5,
  pNarealInhale: 0.16,
  pauseMedianS: 0.22,
  pLongPause: 0.12,
  rallentando: 0.025,
  minRateHz: 3.7,
  maxRateHz: 5.6,
};

const clamp = (x: number, lo: number, hi: number) => Math.min(hi, Math.max(lo, x));
const semis = (st: number) => 2 ** (st / 12);

/** Episode duration (s), skewed: most short, a few long. */
export function drawDuration(rng: Rng, p: StructureParams): number {
  return clamp(1 + rng.logNormal(p.durationMedianS, p.durationLogSd), p.durationMinS, p.durationMaxS);
}

export function planEpisode(
  rng: Rng,
  subject: SubjectStyle,
  p: StructureParams,
  targetDuration: number,
): LaughPlan {
  const { rhythm, voice } = subject;
  const phones: PlannedPhone[] = [];
  const pulses: Pulse[] = [];
  const inhalations: Inhalation[] = [];
  const bouts: Bout[] = [];
  const vowelLabels = Object.keys(voice.vowelWeights) as Phone[];
  const vowelW = vowelLabels.map((v) => voice.vowelWeights[v] ?? 0);
  let t = 0;
  const push = (
    label: Phone,
    dur: number,
    loudness = 0,
    airflow: Airflow = 'none',
    f0: PlannedPhone['f0'] = [0, 0, 0],
  ) => {
    if (dur <= 0) return;
    phones.push({ label, start: t, end: t + dur, loudness, airflow, f0 });
    t += dur;
  };

  // Episode arousal: logit-normal around the subject's mean; long episodes are more intense.
  const logit = Math.log(rhythm.arousalMean / (1 - rhythm.arousalMean));
  const arousal =
    1 /
    (1 +
      Math.exp(
        -(logit + rng.normal(0, 4 / rhythm.arousalConcentration) + 0.35 * Math.log(targetDuration / 4)),
      ));
  const maxEnd = p.durationMaxS - 0.05;

  push('sil', clamp(rng.logNormal(0.2, 0.6), 0.04, 0.8));
  let b = 0;
  while (b === 0 || t < targetDuration - 0.6) {
    // Bout loudness: the episode arc (build-up, then fading) times a per-bout fluctuation.
    const frac = clamp(t / targetDuration, 0, 1);
    const arc = 0.55 + 0.45 * Math.sin(Math.PI * Math.min(1, frac * 1.3));
    const L = clamp(arousal * arc * rng.logNormal(1.05, 0.3), 0.05, 1);
    const rate = clamp(
      rng.normal(rhythm.pulseRateHz + 0.5 * (L - 0.5), rhythm.pulseRateSdHz),
      p.minRateHz + 0.15,
      p.maxRateHz - 0.1,
    );
    let nSyl = Math.round(clamp(rng.logNormal(rhythm.syllablesPerBout * (0.7 + 0.6 * L), 0.4), 1, 14));
    const room = Math.min(maxEnd - t - 0.4, targetDuration + 0.5 - t);
    nSyl = Math.max(1, Math.min(nSyl, Math.floor(room * rate)));
    const boutStart = t;
    const boutF0 =
      voice.f0MedianHz *
      semis(voice.f0LoudnessSemitones * (L - 0.5) + rng.normal(0, voice.f0BoutSdSemitones));

    if (rng.next() < p.pOnsetPlosive) push('plosive', rng.uniform(0.03, 0.07), L, 'exhale');
    else if (rng.next() < p.pOnsetClick) push('click', rng.uniform(0.025, 0.05), L, 'none');
    // Vowel onsets (the pulse peaks' rhythm) sit on the bout's interval grid; each syllable's h leads
    // into its vowel, and the space after a vowel is the next h, or a glottal gap (sil) then the h.
    let volume = 0;
    let onset = t;
    let gapBefore = false;
    for (let s = 0; s < nSyl; s++) {
      const ioi = clamp(
        // Calls slow down along a bout; centred so the bout's median interval stays 1 / rate.
        (1 / rate) * (1 + p.rallentando * (s - (nSyl - 1) / 2)) * (1 + rng.normal(0, 0.04)),
        1 / p.maxRateHz,
        1 / p.minRateHz,
      );
      const accent = (s === 0 ? 1.08 : 1) * (1 - (0.3 * s) / Math.max(1, nSyl)) * rng.logNormal(1, 0.12);
      const A = clamp(L * accent, 0.03, 1);
      const unvoiced = rng.next() < p.pUnvoicedSyllable * (1.6 - A);
      const hasH = unvoiced || rng.next() < p.pAspiration;
      let vowel = vowelLabels[rng.categorical(vowelW)];
      let f0Scale = 1;
      const r = rng.next();
      if (A < 0.55 && r < p.pGrunt) {
        vowel = 'grunt';
        f0Scale = 0.55;
      } else if (A > 0.6 && r < p.pGrunt + p.pCackle) {
        vowel = 'cackle';
        f0Scale = 1.45;
      } else if (r < p.pGrunt + p.pCackle + p.pNasalHum) {
        vowel = 'nasal';
        f0Scale = 0.9;
      }
      const asp: Phone = rng.next() < p.pExhaledNe ? 'ne' : 'fricative';
      const vDur = ioi * rng.uniform(0.36, 0.5);
      const hDur = ioi * rng.uniform(0.3, 0.45);
      if (s === 0) onset = t + (hasH ? hDur : 0);
      const lead = onset - t;
      let hLead = 0;
      if (hasH) {
        hLead = gapBefore && lead > hDur + 0.012 ? hDur : lead;
        push('sil', lead - hLead);
      } else push('sil', lead);
      // F0: bout base, declination along the bout, louder syllable = higher, small rise-fall inside.
      const st =
        -voice.f0DeclinationSemitones * (nSyl > 1 ? s / (nSyl - 1) - 0.5 : 0) +
        0.5 * voice.f0LoudnessSemitones * (A - L) +
        rng.normal(0, voice.f0SyllableSdSemitones);
      const f0Mid = clamp(boutF0 * f0Scale * semis(st), 75, 950);
      const f0: PlannedPhone['f0'] = [
        f0Mid * semis(-rng.uniform(0, 1.5)),
        f0Mid,
        f0Mid * semis(-rng.uniform(0.5, 2.5)),
      ];
      let soundEnd: number;
      if (unvoiced) {
        push(asp, hLead + 0.7 * vDur, A, 'exhale');
        soundEnd = t;
      } else {
        push(asp, hLead, A, 'exhale');
        push(vowel, vDur, A, 'exhale', f0);
        soundEnd = t;
      }
      const pulseStart = onset - (hasH ? Math.max(hLead, Math.min(lead, hDur)) : Math.min(lead, 0.03));
      const peak = unvoiced ? onset : onset + 0.3 * vDur;
      pulses.push({ start: Math.max(0, pulseStart), peak, end: soundEnd + 0.02, amplitude: A, bout: b });
      volume += A * (soundEnd + 0.02 - pulseStart);
      gapBefore = rng.next() < p.pGlottalGap;
      onset += ioi;
    }
    if (rng.next() < p.pEndClick) push('click', rng.uniform(0.025, 0.05), L, 'none');
    else if (rng.next() < p.pEndPlosive) push('plosive', rng.uniform(0.03, 0.06), L, 'exhale');
    bouts.push({ start: boutStart, end: t, loudness: L, rateHz: rate, syllables: nSyl });
    push('sil', clamp(rng.logNormal(0.1, 0.6), 0.02, 0.5));
    // Inhalation: restores the volume just spent; deeper after long loud bouts.
    const last = t >= targetDuration - 0.6 || t > maxEnd - 1.2;
    if (!last || rng.next() < 0.7) {
      const depth = clamp(0.25 + 0.9 * volume, 0.15, 1);
      const dur = clamp(rng.normal(0.2 + 0.45 * depth, 0.06), 0.15, 0.9);
      if (t + dur > maxEnd) break;
      const u = rng.next();
      const label: Phone =
        u < p.pNoisyInhale * (0.7 + 0.6 * L)
          ? 'fricative'
          : u < p.pNoisyInhale + p.pNarealInhale
            ? 'ne'
            : 'sil';
      inhalations.push({ start: t, end: t + dur, depth });
      push(label, dur, label === 'sil' ? 0 : clamp(depth * (0.4 + 0.6 * L), 0.03, 1), 'inhale');
      if (last) break;
      let pause = clamp(rng.logNormal(p.pauseMedianS, 0.8), 0.03, 2.5);
      // A long pause (the laugh dies down, then restarts) only where the episode goes on after it.
      if (rng.next() < p.pLongPause)
        pause += Math.min(rng.uniform(0.8, 3), Math.max(0, targetDuration - 2 - t));
      push('sil', Math.min(pause, Math.max(0.02, maxEnd - 1 - t)));
    }
    b++;
    if (t > maxEnd - 1) break;
  }
  push('sil', clamp(rng.logNormal(0.25, 0.6), 0.05, 1));
  if (t < p.durationMinS) push('sil', p.durationMinS - t);
  return { duration: t, phones, pulses, inhalations, bouts, arousal };
}

/** Intensity label from the physical loudness of a phone. */
function intensityOf(loudness: number, threshold: number): Intensity {
  return loudness >= threshold ? 'high' : 'low';
}

/**
 * The transcription: runs of the same phone merged into one (paper, section 2: "if one phoneme
 * occurs successively several times, the sum ... is viewed as one phoneme duration"); the merged
 * intensity comes from the duration-weighted loudness of the run.
 */
export function transcribe(plan: LaughPlan, threshold: number): PhoneSegment[] {
  const out: PhoneSegment[] = [];
  let i = 0;
  const { phones } = plan;
  while (i < phones.length) {
    let j = i;
    let wl = 0;
    while (j < phones.length && phones[j].label === phones[i].label) {
      wl += phones[j].loudness * (phones[j].end - phones[j].start);
      j++;
    }
    const start = phones[i].start;
    const end = phones[j - 1].end;
    const label = phones[i].label;
    out.push({
      label,
      start,
      end,
      intensity: label === 'sil' ? null : intensityOf(wl / (end - start), threshold),
    });
    i = j;
  }
  return out;
}

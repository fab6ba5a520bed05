/**
 * Source-filter synthesis of the planned laugh (Klatt-style cascade synthesizer):
 * - voicing: a Rosenberg glottal flow pulse train (Rosenberg 1971: raised-cosine opening, quarter-
 *   cosine closing) at the planned F0 contour with jitter and shimmer; its time derivative stands
 *   for the lip radiation;
 * - aspiration (the h of each syllable, noisy inhalations, breathiness): pre-emphasised noise through
 *   the same vocal-tract cascade, so h takes the colour of its vowel;
 * - vocal tract: a cascade of 5 two-pole resonators (Klatt 1980) at the phone's formants;
 * - nareal friction (`ne`): noise through a separate nasal/turbulence branch;
 * - clicks and plosive releases: short decaying noise bursts through a resonator.
 * Amplitudes follow the respiratory drive (respiration.ts), so the energy an analysis extracts is the
 * pulse pressure, and louder bouts were given higher F0 in the plan.
 */
import type { Phone } from '../../core/phonemes.ts';
import type { Rng } from '../../core/prng.ts';
import { FPS } from '../../core/streams.ts';
import type { LaughPlan, PlannedPhone } from './laugh-structure.ts';
import type { RespiratoryDrive } from './respiration.ts';
import type { VoiceStyle } from './subjects.ts';

/** F1 F2 F3 (Hz) and B1 B2 B3 (Hz) of an adult male-ish tract; scaled by VoiceStyle.formantScale. */
export type FormantSet = [number, number, number, number, number, number];

export interface SynthParams {
  sampleRate: number;
  /** Loudness 0..1 maps to -dynamicRangeDb..0 dB. */
  dynamicRangeDb: number;
  /** Level of each sound class relative to a vowel of the same loudness (dB). */
  aspirationDb: number;
  inhaleDb: number;
  narealDb: number;
  nasalDb: number;
  clickDb: number;
  plosiveDb: number;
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
  formants: {
    a: [750, 1250, 2550, 90, 110, 170],
    e: [480, 1850, 2550, 70, 100, 160],
    ic: [400, 1950, 2600, 60, 100, 170],
    o: [520, 900, 2450, 80, 90, 160],
    grunt: [520, 1450, 2400, 120, 150, 200],
    cackle: [820, 1450, 2700, 110, 140, 200],
    nasal: [270, 1050, 2250, 150, 280, 350],
    inhale: [420, 1800, 2700, 180, 250, 300],
  },
  upperFormants: [3400, 4200, 250, 300],
};

const VOICED: ReadonlySet<Phone> = new Set(['a', 'e', 'ic', 'o', 'grunt', 'cackle', 'nasal']);
export const isVoicedPhone = (p: Phone) => VOICED.has(p);

const dbToLin = (db: number) => 10 ** (db / 20);

interface Burst {
  sample: number;
  amp: number;
  decayS: number;
  freq: number;
  bw: number;
}

export interface SynthResult {
  samples: Float32Array;
  /** The F0 that was generated, at 125 fps (0 = unvoiced), for plots and checks. */
  f0Frames: Float64Array;
}

function resonatorCoefs(f: number, bw: number, fs: number, out: Float64Array, o: number): void {
  const c = -Math.exp((-2 * Math.PI * bw) / fs);
  const b = 2 * Math.exp((-Math.PI * bw) / fs) * Math.cos((2 * Math.PI * f) / fs);
  out[o] = 1 - b - c;
  out[o + 1] = b;
  out[o + 2] = c;
}

/** Rosenberg glottal flow at phase u in [0, 1): opening to tp, closing until tp + tn, then closed. */
function rosenberg(u: number, tp: number, tn: number): number {
  if (u < tp) return 0.5 - 0.5 * Math.cos((Math.PI * u) / tp);
  if (u < tp + tn) return Math.cos((Math.PI * (u - tp)) / (2 * tn));
  return 0;
}

export function synthesizeVoice(
  plan: LaughPlan,
  drive: RespiratoryDrive,
  voice: VoiceStyle,
  rng: Rng,
  params: SynthParams = DEFAULT_SYNTH,
): SynthResult {
  const fs = params.sampleRate;
  const cr = drive.rate;
  const nCtl = drive.exhale.length;
  const av = new Float64Array(nCtl);
  const ah = new Float64Array(nCtl);
  const an = new Float64Array(nCtl);
  const f0 = new Float64Array(nCtl);
  const fm = new Float64Array(nCtl * 6);
  const gain = (loud: number) => dbToLin(params.dynamicRangeDb * (Math.min(1, loud) - 1));
  const bursts: Burst[] = [];
  const scaleF = voice.formantScale;
  let current: FormantSet = params.formants.a;
  const phones = plan.phones;

  for (let pi = 0; pi < phones.length; pi++) {
    const ph: PlannedPhone = phones[pi];
    const i0 = Math.max(0, Math.ceil(ph.start * cr));
    const i1 = Math.min(nCtl - 1, Math.floor(ph.end * cr));
    const g = gain(ph.loudness);
    const L = Math.max(ph.loudness, 1e-3);
    const dur = ph.end - ph.start;
    if (VOICED.has(ph.label)) current = params.formants[ph.label];
    else if (ph.label === 'fricative' && ph.airflow === 'exhale') {
      const next = phones[pi + 1];
      current = next && VOICED.has(next.label) ? params.formants[next.label] : params.formants.a;
    } else if (ph.airflow === 'inhale') current = params.formants.inhale;
    const widen = ph.label === 'fricative' ? 1.8 : 1;
    if (ph.label === 'click') {
      bursts.push({
        sample: Math.round((ph.start + 0.004) * fs),
        amp: g * dbToLin(params.clickDb),
        decayS: 0.0008,
        freq: 2800,
        bw: 900,
      });
    } else if (ph.label === 'plosive') {
      bursts.push({
        sample: Math.round((ph.start + 0.6 * dur) * fs),
        amp: g * dbToLin(params.plosiveDb),
        decayS: 0.003,
        freq: 1500,
        bw: 1800,
      });
    }
    for (let i = i0; i <= i1; i++) {
      const t = i / cr;
      const exShape = Math.min(1, drive.exhale[i] / L);
      const inShape = Math.sin((Math.PI * (t - ph.start)) / dur);
      const o = i * 6;
      fm[o] = current[0] * scaleF;
      fm[o + 1] = current[1] * scaleF;
      fm[o + 2] = current[2] * scaleF;
      fm[o + 3] = current[3] * widen;
      fm[o + 4] = current[4] * widen;
      fm[o + 5] = current[5] * widen;
      if (VOICED.has(ph.label)) {
        av[i] = g * exShape * (ph.label === 'nasal' ? dbToLin(params.nasalDb) : 1);
        const u = (t - ph.start) / dur;
        const [a, m, b] = ph.f0;
        f0[i] = u < 0.5 ? a * (m / a) ** (2 * u) : m * (b / m) ** (2 * u - 1);
      } else if (ph.label === 'fricative') {
        ah[i] =
          ph.airflow === 'inhale'
            ? g * dbToLin(params.inhaleDb) * inShape
            : g * dbToLin(params.aspirationDb) * exShape;
      } else if (ph.label === 'ne') {
        an[i] = g * dbToLin(params.narealDb) * (ph.airflow === 'inhale' ? inShape : exShape);
      } else if (ph.label === 'plosive') {
        const u = (t - ph.start) / dur;
        if (u > 0.6) ah[i] = g * dbToLin(params.aspirationDb) * (1 - u) * 2.5;
      }
      if (f0[i] === 0 && i > 0) f0[i] = f0[i - 1];
    }
  }
  // The fill leaves the first control frames of an utterance at 0 Hz: carry the first F0 back.
  let firstF0 = 0;
  for (let i = 0; i < nCtl && firstF0 === 0; i++) firstF0 = f0[i];
  for (let i = 0; i < nCtl && f0[i] === 0; i++) f0[i] = firstF0 || 200;
  for (let i = 1; i < nCtl; i++)
    if (fm[i * 6] === 0) for (let k = 0; k < 6; k++) fm[i * 6 + k] = fm[(i - 1) * 6 + k];
  if (fm[0] === 0) for (let i = 0; i < nCtl && fm[i * 6] === 0; i++) fm.set(params.formants.a, i * 6);

  // One-pole smoothing of the controls (articulators and muscles are not instantaneous).
  const ka = 1 - Math.exp(-1 / (params.ampSmoothingS * cr));
  const kf = 1 - Math.exp(-1 / (params.formantSmoothingS * cr));
  for (let i = 1; i < nCtl; i++) {
    av[i] = av[i - 1] + ka * (av[i] - av[i - 1]);
    ah[i] = ah[i - 1] + ka * (ah[i] - ah[i - 1]);
    an[i] = an[i - 1] + ka * (an[i] - an[i - 1]);
    for (let k = 0; k < 6; k++)
      fm[i * 6 + k] = fm[(i - 1) * 6 + k] + kf * (fm[i * 6 + k] - fm[(i - 1) * 6 + k]);
  }

  const nS = Math.round(plan.duration * fs);
  const out = new Float32Array(nS);
  const coefs = new Float64Array(15);
  const state = new Float64Array(10);
  const [f4, f5, b4, b5] = params.upperFormants;
  resonatorCoefs(f4 * scaleF, b4, fs, coefs, 9);
  resonatorCoefs(f5 * scaleF, b5, fs, coefs, 12);
  // Nareal branch: nasal resonance plus turbulence band.
  const neC = new Float64Array(6);
  resonatorCoefs(300, 200, fs, neC, 0);
  resonatorCoefs(2600, 1800, fs, neC, 3);
  let ne1a = 0;
  let ne1b = 0;
  let ne2a = 0;
  let ne2b = 0;
  const tp = voice.openQuotient * 0.7;
  const tn = voice.openQuotient * 0.3;
  let phase = 0;
  let periodScale = 1;
  let ampScale = 1;
  let gPrev = 0;
  let nPrev = 0;
  const u32 = 2.3283064365386963e-10;
  // Per-sample noise from an inline xorshift32 seeded by the Rng (deterministic, cheaper than Rng calls).
  let xs = rng.nextUint32() | 1;
  const white01 = () => {
    xs ^= xs << 13;
    xs ^= xs >>> 17;
    xs ^= xs << 5;
    return (xs >>> 0) * u32;
  };
  const floor = dbToLin(params.noiseFloorDb) * Math.sqrt(3);
  let ctl = -1;
  for (let s = 0; s < nS; s++) {
    const x = (s / fs) * cr;
    const k = Math.min(nCtl - 2, Math.floor(x));
    const fr = x - k;
    if (k !== ctl) {
      ctl = k;
      const o = k * 6;
      resonatorCoefs(fm[o], fm[o + 3], fs, coefs, 0);
      resonatorCoefs(fm[o + 1], fm[o + 4], fs, coefs, 3);
      resonatorCoefs(fm[o + 2], fm[o + 5], fs, coefs, 6);
    }
    const a = av[k] + fr * (av[k + 1] - av[k]);
    const h = ah[k] + fr * (ah[k + 1] - ah[k]);
    const nz = an[k] + fr * (an[k + 1] - an[k]);
    // Glottal source with jitter (period) and shimmer (amplitude), redrawn each period.
    phase += (f0[k] / fs) * periodScale;
    if (phase >= 1) {
      phase -= 1;
      periodScale = 1 / (1 + voice.jitter * rng.normal());
      ampScale = Math.max(0.2, 1 + voice.shimmer * rng.normal());
    }
    const g = rosenberg(phase, tp, tn);
    // The derivative's amplitude grows with F0; half of that growth is compensated (sqrt), so high
    // voices stay louder, as in real laughs, without clipping.
    const dg = (g - gPrev) * (fs / 2000) * Math.sqrt(200 / f0[k]);
    gPrev = g;
    const noise = white01() * 2 - 1;
    const white = noise - 0.9 * nPrev;
    nPrev = noise;
    let v = a * ampScale * dg + white * (h + a * voice.breathiness * (g > 0 ? 1 : 0.3));
    for (let r = 0; r < 5; r++) {
      const c = r * 3;
      const y = coefs[c] * v + coefs[c + 1] * state[r * 2] + coefs[c + 2] * state[r * 2 + 1];
      state[r * 2 + 1] = state[r * 2];
      state[r * 2] = y;
      v = y;
    }
    let y = v;
    if (nz > 1e-7) {
      const y1 = neC[0] * white + neC[1] * ne1a + neC[2] * ne1b;
      ne1b = ne1a;
      ne1a = y1;
      const y2 = neC[3] * white + neC[4] * ne2a + neC[5] * ne2b;
      ne2b = ne2a;
      ne2a = y2;
      y += nz * (0.6 * y1 + 2.5 * y2);
    }
    out[s] = y * params.outputGain + floor * (white01() * 2 - 1);
  }
  for (const b of bursts) {
    const bc = new Float64Array(3);
    resonatorCoefs(b.freq * scaleF, b.bw, fs, bc, 0);
    let z1 = 0;
    let z2 = 0;
    const len = Math.round(b.decayS * 8 * fs);
    for (let i = 0; i < len && b.sample + i < nS; i++) {
      const e = Math.exp(-i / (b.decayS * fs));
      const y = bc[0] * (white01() * 2 - 1) * e + bc[1] * z1 + bc[2] * z2;
      z2 = z1;
      z1 = y;
      if (b.sample + i >= 0) out[b.sample + i] += y * b.amp * params.outputGain * 4;
    }
  }
  for (let s = 0; s < nS; s++) {
    const y = out[s];
    const m = Math.abs(y);
    if (m > 0.9) out[s] = Math.sign(y) * (0.9 + 0.1 * Math.tanh((m - 0.9) / 0.1));
  }

  // The generated F0 at the motion frame rate: voiced where a voiced phone sounds.
  const nF = Math.round(plan.duration * FPS);
  const f0Frames = new Float64Array(nF);
  let pi = 0;
  for (let f = 0; f < nF; f++) {
    const t = f / FPS;
    while (pi < phones.length - 1 && phones[pi].end <= t) pi++;
    const ph = phones[pi];
    const i = Math.min(nCtl - 1, Math.round(t * cr));
    if (
      VOICED.has(ph.label) &&
      av[i] > 0.15 * gain(ph.loudness) * (ph.label === 'nasal' ? dbToLin(params.nasalDb) : 1)
    ) {
      f0Frames[f] = f0[i];
    }
  }
  return { samples: out, f0Frames };
}

/**
 * Source-filter rendering of a laugh's phone score with a Voice (Klatt-style cascade synthesizer):
 * - voicing: a Rosenberg glottal flow pulse train (Rosenberg 1971) at the score's F0 with jitter
 *   and shimmer; its time derivative stands for the lip radiation;
 * - aspiration (the h of each syllable, noisy inhalations, breathiness): pre-emphasised noise through
 *   the same vocal-tract cascade, so h takes the colour of its vowel;
 * - vocal tract: a cascade of 5 two-pole resonators (Klatt 1980) at the phone's formants;
 * - nareal friction (`ne`): noise through a separate bank of resonators;
 * - clicks and plosive releases: short decaying noise bursts through a resonator;
 * - the recording chain: gain, noise floor, optional band limit, soft clipping.
 * Amplitudes follow the score's expiratory drive when it has one (the pulse pressure), else they
 * are flat within each phone (smoothed by `levels.smoothingS`).
 */
import type { Phone } from '../core/phonemes.ts';
import { cos, exp, pow, sin, tanh } from '../core/portable-math.ts';
import type { Rng } from '../core/prng.ts';
import { FPS } from '../core/streams.ts';
import { butterworth2, resonatorCoefs } from './filters.ts';
import { kernelSampleLoop } from './voice-kernel.ts';
import { type FormantSet, VOICED_PHONES, type Voice } from './voice.ts';

/** One phone to render. */
export interface ScorePhone {
  label: Phone;
  /** Seconds; the phones of a score are contiguous from 0 to its duration. */
  start: number;
  end: number;
  /** Physical loudness in [0, 1] (0 for silence). */
  loudness: number;
  /** Inhaled fricatives and nareal sounds get a half-sine envelope instead of the drive's. */
  airflow: 'exhale' | 'inhale' | 'none';
  /** F0 at start, middle and end of a voiced phone (Hz; geometric glide between); 0 if unvoiced. */
  f0: [number, number, number];
}

export interface VoiceScore {
  duration: number;
  phones: ScorePhone[];
  /**
   * Expiratory drive on a control grid (rate Hz, index i at i / rate, length >= duration * rate + 1):
   * inside an exhaled phone the amplitude is min(1, exhale / loudness) times the phone's level.
   */
  drive?: { rate: number; exhale: ArrayLike<number> };
  /** F0 contour (Hz, 0 = none) that replaces the phones' F0 triples where it is > 0. */
  pitch?: { fps: number; hz: ArrayLike<number> };
}

export interface RenderedVoice {
  sampleRate: number;
  samples: Float32Array;
  /** The F0 that was generated, at 125 fps (0 = unvoiced), for plots and checks. */
  f0Frames: Float64Array;
}

/** Control rate used when the score brings no drive (Hz). */
export const DEFAULT_CONTROL_RATE = 1000;

const dbToLin = (db: number) => pow(10, db / 20);

export interface Burst {
  sample: number;
  amp: number;
  decayS: number;
  freq: number;
  bw: number;
}

function contourAt(p: NonNullable<VoiceScore['pitch']>, t: number): number {
  const x = t * p.fps;
  const k = Math.floor(x);
  if (k < 0 || k + 1 >= p.hz.length) return k === p.hz.length - 1 ? p.hz[k] : 0;
  const a = p.hz[k];
  const b = p.hz[k + 1];
  if (!(a > 0) || !(b > 0)) return a > 0 && x - k < 0.5 ? a : b > 0 && x - k >= 0.5 ? b : 0;
  return a + (x - k) * (b - a);
}

/**
 * The control tracks a renderer plays (control rate `cr`): voicing, aspiration and nareal amplitudes,
 * F0, the tract's formants (F1-F3, B1-B3 per control frame, scaled) after the one-pole smoothing of
 * the articulators, and the bursts. Shared by the source-filter renderer and render-spectral.ts, so
 * both read a score the same way.
 */
export interface VoiceControls {
  cr: number;
  nCtl: number;
  av: Float64Array;
  ah: Float64Array;
  an: Float64Array;
  f0: Float64Array;
  fm: Float64Array;
  bursts: Burst[];
  /** Linear level of a phone loudness in [0, 1]. */
  gain: (loud: number) => number;
  /** Formant frequency (Hz) of the unscaled table, scaled and kept under 0.45 fs. */
  fHz: (f: number) => number;
}

export function voiceControls(score: VoiceScore, voice: Voice): VoiceControls {
  const fs = voice.recording.sampleRate;
  const lv = voice.levels;
  const cr = score.drive?.rate ?? DEFAULT_CONTROL_RATE;
  const nCtl = score.drive?.exhale.length ?? Math.ceil(score.duration * cr) + 1;
  const exhale = score.drive?.exhale;
  const av = new Float64Array(nCtl);
  const ah = new Float64Array(nCtl);
  const an = new Float64Array(nCtl);
  const f0 = new Float64Array(nCtl);
  const fm = new Float64Array(nCtl * 6);
  const gain = (loud: number) => dbToLin(lv.dynamicRangeDb * (Math.min(1, loud) - 1));
  const bursts: Burst[] = [];
  const formants = voice.tract.formants;
  const scaleF = voice.tract.formantScale;
  const nyquistSafe = 0.45 * fs;
  const fHz = (f: number) => Math.min(f * scaleF, nyquistSafe);
  let current: FormantSet = formants.a;
  const phones = score.phones;
  const formantsOf = (p: Phone): FormantSet => formants[p] ?? formants.a;
  const nasalLin = dbToLin(lv.nasalDb);
  const inhaleLin = dbToLin(lv.inhaleDb);
  const aspirationLin = dbToLin(lv.aspirationDb);
  const narealLin = dbToLin(lv.narealDb);
  const inShapeAt = (t: number, ph: ScorePhone) => sin((Math.PI * (t - ph.start)) / (ph.end - ph.start));

  for (let pi = 0; pi < phones.length; pi++) {
    const ph = phones[pi];
    const i0 = Math.max(0, Math.ceil(ph.start * cr));
    const i1 = Math.min(nCtl - 1, Math.floor(ph.end * cr));
    const g = gain(ph.loudness);
    const L = Math.max(ph.loudness, 1e-3);
    const dur = ph.end - ph.start;
    const voiced = VOICED_PHONES.has(ph.label);
    if (voiced) current = formantsOf(ph.label);
    else if (ph.label === 'fricative' && ph.airflow === 'exhale') {
      const next = phones[pi + 1];
      current = next && VOICED_PHONES.has(next.label) ? formantsOf(next.label) : formants.a;
    } else if (ph.airflow === 'inhale') current = formants.inhale ?? formants.a;
    const widen = ph.label === 'fricative' ? voice.tract.fricativeBandwidthScale : 1;
    const burst =
      ph.label === 'click' ? voice.bursts.click : ph.label === 'plosive' ? voice.bursts.plosive : null;
    if (burst) {
      bursts.push({
        sample: Math.round((ph.start + burst.offsetS + burst.atShare * dur) * fs),
        amp: g * dbToLin(ph.label === 'click' ? lv.clickDb : lv.plosiveDb),
        decayS: burst.decayS,
        freq: burst.freqHz,
        bw: burst.bandwidthHz,
      });
    }
    for (let i = i0; i <= i1; i++) {
      const t = i / cr;
      const exShape = exhale ? Math.min(1, exhale[i] / L) : 1;
      const o = i * 6;
      fm[o] = fHz(current[0]);
      fm[o + 1] = fHz(current[1]);
      fm[o + 2] = fHz(current[2]);
      fm[o + 3] = current[3] * widen;
      fm[o + 4] = current[4] * widen;
      fm[o + 5] = current[5] * widen;
      if (voiced) {
        av[i] = g * exShape * (ph.label === 'nasal' ? nasalLin : 1);
        const c = score.pitch ? contourAt(score.pitch, t) : 0;
        if (c > 0) f0[i] = c;
        else {
          const u = (t - ph.start) / dur;
          const [a, m, b] = ph.f0;
          f0[i] = u < 0.5 ? a * pow(m / a, 2 * u) : m * pow(b / m, 2 * u - 1);
        }
      } else if (ph.label === 'fricative') {
        ah[i] = ph.airflow === 'inhale' ? g * inhaleLin * inShapeAt(t, ph) : g * aspirationLin * exShape;
      } else if (ph.label === 'ne') {
        an[i] = g * narealLin * (ph.airflow === 'inhale' ? inShapeAt(t, ph) : exShape);
      } else if (ph.label === 'plosive') {
        const u = (t - ph.start) / dur;
        if (u > 0.6) ah[i] = g * aspirationLin * (1 - u) * 2.5;
      }
      if (f0[i] === 0 && i > 0) f0[i] = f0[i - 1];
    }
  }
  // The fill leaves the first control frames of an utterance at 0 Hz: carry the first F0 back.
  let firstF0 = 0;
  for (let i = 0; i < nCtl && firstF0 === 0; i++) firstF0 = f0[i];
  for (let i = 0; i < nCtl && f0[i] === 0; i++) f0[i] = firstF0 || 200;
  // Frames no phone covers (a score with gaps) keep the last F0: the source never sees 0 Hz.
  for (let i = 1; i < nCtl; i++) if (f0[i] === 0) f0[i] = f0[i - 1];
  for (let i = 1; i < nCtl; i++)
    if (fm[i * 6] === 0) for (let k = 0; k < 6; k++) fm[i * 6 + k] = fm[(i - 1) * 6 + k];
  // A leading stretch before any phone set the tract gets the table's unscaled `a` (the
  // simulated corpus' behaviour; nothing sounds there but the noise floor, which bypasses the tract).
  if (fm[0] === 0) for (let i = 0; i < nCtl && fm[i * 6] === 0; i++) fm.set(formants.a, i * 6);

  // One-pole smoothing of the controls (articulators and muscles are not instantaneous).
  const ka = 1 - exp(-1 / (lv.smoothingS * cr));
  const kf = 1 - exp(-1 / (voice.tract.smoothingS * cr));
  for (let i = 1; i < nCtl; i++) {
    av[i] = av[i - 1] + ka * (av[i] - av[i - 1]);
    ah[i] = ah[i - 1] + ka * (ah[i] - ah[i - 1]);
    an[i] = an[i - 1] + ka * (an[i] - an[i - 1]);
    for (let k = 0; k < 6; k++)
      fm[i * 6 + k] = fm[(i - 1) * 6 + k] + kf * (fm[i * 6 + k] - fm[(i - 1) * 6 + k]);
  }
  return { cr, nCtl, av, ah, an, f0, fm, bursts, gain, fHz };
}

/** Renders the score with the voice; `rng` drives jitter, shimmer and every noise source. */
export function renderVoice(score: VoiceScore, voice: Voice, rng: Rng): RenderedVoice {
  const fs = voice.recording.sampleRate;
  const ctl = voiceControls(score, voice);
  const { cr, nCtl, av, ah, an, f0, fm, bursts, fHz } = ctl;
  const nyquistSafe = 0.45 * fs;
  const rec = voice.recording;
  const nS = Math.round(score.duration * fs);
  const out = new Float32Array(nS);
  const coefs = new Float64Array(15);
  const [f4, f5, b4, b5] = voice.tract.upperFormants;
  resonatorCoefs(fHz(f4), b4, fs, coefs, 9);
  resonatorCoefs(fHz(f5), b5, fs, coefs, 12);
  const nareal = voice.frication.nareal;
  const neC = new Float64Array(nareal.length * 3);
  nareal.forEach((r, j) => {
    resonatorCoefs(Math.min(r.freqHz, nyquistSafe), r.bandwidthHz, fs, neC, j * 3);
  });
  const neState = new Float64Array(nareal.length * 2);
  const tp = voice.source.openQuotient * 0.7;
  const tn = voice.source.openQuotient * 0.3;
  const tpn = tp + tn;
  const tn2 = 2 * tn;
  const { jitter, shimmer, breathiness } = voice.source;
  const preEmphasis = voice.frication.preEmphasis;
  const u32 = 2.3283064365386963e-10;
  // Per-sample noise from an inline xorshift32 seeded by the Rng (deterministic, cheaper than Rng calls).
  let xs = rng.nextUint32() | 1;
  const white01 = () => {
    xs ^= xs << 13;
    xs ^= xs >>> 17;
    xs ^= xs << 5;
    return (xs >>> 0) * u32;
  };
  const floor = dbToLin(rec.noiseFloorDb) * Math.sqrt(3);
  const kernelWord = kernelSampleLoop(
    {
      av,
      ah,
      an,
      f0,
      fm,
      scalars: [fs, cr, tp, tn, jitter, shimmer, breathiness, preEmphasis, floor, rec.outputGain],
      upper: coefs.subarray(9, 15),
      narealCoefs: neC,
      narealGains: nareal.map((r) => r.gain),
      rng,
      noiseWord: xs,
    },
    out,
  );
  if (kernelWord !== null) xs = kernelWord;
  else xs = sampleLoop();
  // The JS sample loop (the kernel's reference; it runs where WebAssembly cannot).
  function sampleLoop(): number {
    let phase = 0;
    let periodScale = 1;
    let ampScale = 1;
    let gPrev = 0;
    let nPrev = 0;
    let ctl = -1;
    let w32 = xs;
    // Per control frame: the period step and the derivative's F0 compensation (the same operations as
    // per sample, evaluated once).
    let step = 0;
    let f0Comp = 0;
    const fsOver2000 = fs / 2000;
    // The cascade's coefficients and states in locals rather than typed arrays (the page's V8 checks
    // every typed-array access); the arithmetic is the loop's, in the same order.
    let a0 = 0;
    let b0 = 0;
    let c0 = 0;
    let a1 = 0;
    let b1 = 0;
    let c1 = 0;
    let a2 = 0;
    let b2 = 0;
    let c2 = 0;
    const a3 = coefs[9];
    const b3 = coefs[10];
    const c3 = coefs[11];
    const a4 = coefs[12];
    const b4c = coefs[13];
    const c4 = coefs[14];
    let y0 = 0;
    let z0 = 0;
    let y1 = 0;
    let z1 = 0;
    let y2 = 0;
    let z2 = 0;
    let y3 = 0;
    let z3 = 0;
    let y4 = 0;
    let z4 = 0;
    let avK = 0;
    let avD = 0;
    let ahK = 0;
    let ahD = 0;
    let anK = 0;
    let anD = 0;
    for (let s = 0; s < nS; s++) {
      const x = (s / fs) * cr;
      const k = Math.min(nCtl - 2, Math.floor(x));
      const fr = x - k;
      if (k !== ctl) {
        const o = k * 6;
        // The tract's coefficients, unless its formants are those of the previous frame (a held tract).
        const p = ctl * 6;
        if (
          ctl < 0 ||
          fm[o] !== fm[p] ||
          fm[o + 1] !== fm[p + 1] ||
          fm[o + 2] !== fm[p + 2] ||
          fm[o + 3] !== fm[p + 3] ||
          fm[o + 4] !== fm[p + 4] ||
          fm[o + 5] !== fm[p + 5]
        ) {
          resonatorCoefs(fm[o], fm[o + 3], fs, coefs, 0);
          resonatorCoefs(fm[o + 1], fm[o + 4], fs, coefs, 3);
          resonatorCoefs(fm[o + 2], fm[o + 5], fs, coefs, 6);
        }
        ctl = k;
        a0 = coefs[0];
        b0 = coefs[1];
        c0 = coefs[2];
        a1 = coefs[3];
        b1 = coefs[4];
        c1 = coefs[5];
        a2 = coefs[6];
        b2 = coefs[7];
        c2 = coefs[8];
        step = f0[k] / fs;
        f0Comp = Math.sqrt(200 / f0[k]);
        avK = av[k];
        avD = av[k + 1] - av[k];
        ahK = ah[k];
        ahD = ah[k + 1] - ah[k];
        anK = an[k];
        anD = an[k + 1] - an[k];
      }
      const a = avK + fr * avD;
      const h = ahK + fr * ahD;
      const nz = anK + fr * anD;
      // Glottal source with jitter (period) and shimmer (amplitude), redrawn each period.
      phase += step * periodScale;
      if (phase >= 1) {
        phase -= 1;
        periodScale = 1 / (1 + jitter * rng.normal());
        ampScale = Math.max(0.2, 1 + shimmer * rng.normal());
      }
      // Rosenberg (1971) glottal flow: raised-cosine opening until tp, quarter-cosine closing until
      // tp + tn, then closed (written out here: the page's V8 did not inline it as a function).
      const g =
        phase < tp
          ? 0.5 - 0.5 * cos((Math.PI * phase) / tp)
          : phase < tpn
            ? cos((Math.PI * (phase - tp)) / tn2)
            : 0;
      // The derivative's amplitude grows with F0; half of that growth is compensated (sqrt), so high
      // voices stay louder, as in real laughs, without clipping.
      const dg = (g - gPrev) * fsOver2000 * f0Comp;
      gPrev = g;
      // white01(), stepped on a local: a captured variable holding a full 32-bit value is boxed on
      // every write where V8 compresses pointers (the page), which left the page collecting garbage.
      w32 ^= w32 << 13;
      w32 ^= w32 >>> 17;
      w32 ^= w32 << 5;
      const noise = (w32 >>> 0) * u32 * 2 - 1;
      const white = noise - preEmphasis * nPrev;
      nPrev = noise;
      const v = a * ampScale * dg + white * (h + a * breathiness * (g > 0 ? 1 : 0.3));
      // Five two-pole resonators in cascade: y_r = A v + B y_r[-1] + C y_r[-2], v = y_r.
      const r0 = a0 * v + b0 * y0 + c0 * z0;
      z0 = y0;
      y0 = r0;
      const r1 = a1 * r0 + b1 * y1 + c1 * z1;
      z1 = y1;
      y1 = r1;
      const r2 = a2 * r1 + b2 * y2 + c2 * z2;
      z2 = y2;
      y2 = r2;
      const r3 = a3 * r2 + b3 * y3 + c3 * z3;
      z3 = y3;
      y3 = r3;
      const r4 = a4 * r3 + b4c * y4 + c4 * z4;
      z4 = y4;
      y4 = r4;
      let y = r4;
      if (nz > 1e-7) {
        let sum = 0;
        for (let j = 0; j < nareal.length; j++) {
          const c = j * 3;
          const yj = neC[c] * white + neC[c + 1] * neState[j * 2] + neC[c + 2] * neState[j * 2 + 1];
          neState[j * 2 + 1] = neState[j * 2];
          neState[j * 2] = yj;
          sum = j === 0 ? nareal[j].gain * yj : sum + nareal[j].gain * yj;
        }
        y += nz * sum;
      }
      w32 ^= w32 << 13;
      w32 ^= w32 >>> 17;
      w32 ^= w32 << 5;
      out[s] = y * rec.outputGain + floor * ((w32 >>> 0) * u32 * 2 - 1);
    }
    return w32;
  }
  for (const b of bursts) {
    const bc = new Float64Array(3);
    resonatorCoefs(fHz(b.freq), b.bw, fs, bc, 0);
    let z1 = 0;
    let z2 = 0;
    const len = Math.round(b.decayS * 8 * fs);
    for (let i = 0; i < len && b.sample + i < nS; i++) {
      const e = exp(-i / (b.decayS * fs));
      const y = bc[0] * (white01() * 2 - 1) * e + bc[1] * z1 + bc[2] * z2;
      z2 = z1;
      z1 = y;
      if (b.sample + i >= 0) out[b.sample + i] += y * b.amp * rec.outputGain * voice.bursts.gain;
    }
  }
  bandLimitAndClip(out, voice);
  return { sampleRate: fs, samples: out, f0Frames: generatedF0Frames(score, voice, ctl) };
}

/** The recording chain after the noise floor: the optional band limit, then soft clipping. */
export function bandLimitAndClip(out: Float32Array, voice: Voice): void {
  const rec = voice.recording;
  const fs = rec.sampleRate;
  if (rec.highPassHz > 0) butterworth2(out, fs, rec.highPassHz, 'high');
  if (rec.lowPassHz > 0) butterworth2(out, fs, rec.lowPassHz, 'low');
  const knee = rec.softClipKnee;
  const room = rec.softClipRange;
  for (let s = 0; s < out.length; s++) {
    const y = out[s];
    const m = Math.abs(y);
    if (m > knee) out[s] = Math.sign(y) * (knee + room * tanh((m - knee) / room));
  }
}

/** The generated F0 at the motion frame rate: voiced where a voiced phone sounds. */
export function generatedF0Frames(score: VoiceScore, voice: Voice, ctl: VoiceControls): Float64Array {
  const { av, f0, cr, nCtl, gain } = ctl;
  const phones = score.phones;
  const nasal = dbToLin(voice.levels.nasalDb);
  const nF = Math.round(score.duration * FPS);
  const f0Frames = new Float64Array(nF);
  let pi = 0;
  for (let f = 0; f < nF; f++) {
    const t = f / FPS;
    while (pi < phones.length - 1 && phones[pi].end <= t) pi++;
    const ph = phones[pi];
    if (!ph) break;
    const i = Math.min(nCtl - 1, Math.round(t * cr));
    if (
      VOICED_PHONES.has(ph.label) &&
      av[i] > 0.15 * gain(ph.loudness) * (ph.label === 'nasal' ? nasal : 1)
    ) {
      f0Frames[f] = f0[i];
    }
  }
  return f0Frames;
}

/**
 * Channel and room augmentation of the simulated training audio, so the transcriber meets the
 * conditions of real recordings (the simulated corpus has one clean, calibrated channel): synthetic
 * room reverb, band limits (telephone, codec low-pass, small-microphone high-pass), additive noise
 * at 10-40 dB SNR (white, pink, brown), resampling to 16-48 kHz, a random gain of +-20 dB, mild
 * clipping and a DC offset. Everything is O(samples) and seeded: the same Rng state gives the same
 * samples. Labels stay as they are (reverb tails of up to a few tens of ms are left in the next phone).
 */
import type { Rng } from '../core/prng.ts';
import type { AudioData } from '../core/types.ts';

/** Multiplies by 10^(db/20). */
export function applyGain(x: Float32Array, db: number): Float32Array {
  const g = 10 ** (db / 20);
  return x.map((v) => v * g);
}

/** Mean square of the louder half of 20 ms blocks: the level of the sound, not of its pauses. */
export function activePower(x: Float32Array, sampleRate: number): number {
  const hop = Math.max(1, Math.round(0.02 * sampleRate));
  const p: number[] = [];
  for (let i = 0; i + hop <= x.length; i += hop) {
    let s = 0;
    for (let j = i; j < i + hop; j++) s += x[j] * x[j];
    p.push(s / hop);
  }
  if (p.length === 0) return 0;
  p.sort((a, b) => a - b);
  const top = p.slice(Math.floor(p.length / 2));
  return top.reduce((a, b) => a + b, 0) / top.length;
}

export type NoiseColour = 'white' | 'pink' | 'brown';

/** Noise of the given colour with unit mean square (pink: Kellet's filter; brown: leaky integrator). */
export function colouredNoise(n: number, colour: NoiseColour, rng: Rng): Float32Array {
  const out = new Float32Array(n);
  let b0 = 0;
  let b1 = 0;
  let b2 = 0;
  let br = 0;
  for (let i = 0; i < n; i++) {
    const w = rng.normal(0, 1);
    if (colour === 'white') out[i] = w;
    else if (colour === 'pink') {
      b0 = 0.99765 * b0 + w * 0.099046;
      b1 = 0.963 * b1 + w * 0.2965164;
      b2 = 0.57 * b2 + w * 1.0526913;
      out[i] = b0 + b1 + b2 + w * 0.1848;
    } else {
      br = 0.995 * br + w * 0.1;
      out[i] = br;
    }
  }
  let ms = 0;
  for (let i = 0; i < n; i++) ms += out[i] * out[i];
  const g = ms > 0 ? 1 / Math.sqrt(ms / n) : 0;
  for (let i = 0; i < n; i++) out[i] *= g;
  return out;
}

/** Adds noise at `snrDb` below the sound's active power (activePower). */
export function addNoise(
  x: Float32Array,
  sampleRate: number,
  snrDb: number,
  colour: NoiseColour,
  rng: Rng,
): Float32Array {
  const p = activePower(x, sampleRate);
  const noise = colouredNoise(x.length, colour, rng);
  const g = Math.sqrt(p / 10 ** (snrDb / 10));
  return x.map((v, i) => v + g * noise[i]);
}

/** RBJ-cookbook biquad, direct form I, applied in place on a copy. */
function biquad(x: Float32Array, b: [number, number, number], a: [number, number]): Float32Array {
  const y = new Float32Array(x.length);
  let x1 = 0;
  let x2 = 0;
  let y1 = 0;
  let y2 = 0;
  for (let i = 0; i < x.length; i++) {
    const v = b[0] * x[i] + b[1] * x1 + b[2] * x2 - a[0] * y1 - a[1] * y2;
    x2 = x1;
    x1 = x[i];
    y2 = y1;
    y1 = v;
    y[i] = v;
  }
  return y;
}

/**
 * Butterworth-Q (0.7071) low- or high-pass biquad at fc (bilinear transform); `order` 2, 4 or 8
 * is 1, 2 or 4 of them in cascade (each -3 dB at fc).
 */
export function butterworth(
  x: Float32Array,
  sampleRate: number,
  fc: number,
  type: 'lowpass' | 'highpass',
  order: 2 | 4 | 8 = 4,
): Float32Array {
  if (fc >= 0.49 * sampleRate) return type === 'lowpass' ? Float32Array.from(x) : new Float32Array(x.length);
  const w0 = (2 * Math.PI * fc) / sampleRate;
  const alpha = Math.sin(w0) / (2 * Math.SQRT1_2);
  const c = Math.cos(w0);
  const a0 = 1 + alpha;
  const b: [number, number, number] =
    type === 'lowpass'
      ? [(1 - c) / 2 / a0, (1 - c) / a0, (1 - c) / 2 / a0]
      : [(1 + c) / 2 / a0, -(1 + c) / a0, (1 + c) / 2 / a0];
  const a: [number, number] = [(-2 * c) / a0, (1 - alpha) / a0];
  let y = biquad(x, b, a);
  for (let k = 2; k < order; k += 2) y = biquad(y, b, a);
  return y;
}

/**
 * Schroeder reverberator (4 parallel combs + 2 allpasses), comb gains 10^(-3 d / rt60) so every
 * comb decays by 60 dB in rt60 seconds; the wet path is mixed `drrDb` below the dry signal's power.
 */
export function schroederReverb(
  x: Float32Array,
  sampleRate: number,
  rt60: number,
  drrDb: number,
  rng: Rng,
): Float32Array {
  const base = [0.0297, 0.0371, 0.0411, 0.0437];
  const n = x.length;
  const wet = new Float32Array(n);
  const scale = rng.uniform(0.8, 1.25); // room size
  for (const d0 of base) {
    const d = Math.max(1, Math.round(d0 * scale * sampleRate));
    const g = 10 ** ((-3 * (d / sampleRate)) / rt60);
    const buf = new Float32Array(n);
    for (let i = 0; i < n; i++) buf[i] = x[i] + (i >= d ? g * buf[i - d] : 0);
    for (let i = 0; i < n; i++) wet[i] += buf[i] * 0.25;
  }
  let y = wet;
  for (const [d0, g] of [
    [0.005, 0.7],
    [0.0017, 0.7],
  ] as const) {
    const d = Math.max(1, Math.round(d0 * sampleRate));
    const out = new Float32Array(n);
    for (let i = 0; i < n; i++) {
      const xd = i >= d ? y[i - d] : 0;
      const yd = i >= d ? out[i - d] : 0;
      out[i] = -g * y[i] + xd + g * yd;
    }
    y = out;
  }
  let pd = 0;
  let pw = 0;
  for (let i = 0; i < n; i++) {
    pd += x[i] * x[i];
    pw += y[i] * y[i];
  }
  const gw = pw > 0 ? Math.sqrt(pd / pw / 10 ** (drrDb / 10)) : 0;
  return x.map((v, i) => v + gw * y[i]);
}

/** Resampling by linear interpolation after a low-pass at 0.45 x the lower rate (anti-aliasing). */
export function resampleAudio(x: Float32Array, fromRate: number, toRate: number): Float32Array {
  if (fromRate === toRate) return Float32Array.from(x);
  const src = toRate < fromRate ? butterworth(x, fromRate, 0.45 * toRate, 'lowpass', 8) : x;
  const n = Math.max(0, Math.round((x.length * toRate) / fromRate));
  const out = new Float32Array(n);
  const r = fromRate / toRate;
  for (let i = 0; i < n; i++) {
    const t = i * r;
    const j = Math.floor(t);
    const f = t - j;
    const a = src[Math.min(j, src.length - 1)];
    const b = src[Math.min(j + 1, src.length - 1)];
    out[i] = a + f * (b - a);
  }
  return out;
}

/** Hard clipping at +-level. */
export function clip(x: Float32Array, level: number): Float32Array {
  return x.map((v) => Math.max(-level, Math.min(level, v)));
}

export const AUGMENT_RATES = [16000, 22050, 32000, 44100, 48000] as const;

export interface AugmentOptions {
  /** Gain is uniform in +-gainDb. */
  gainDb: number;
  noiseProbability: number;
  snrDb: [number, number];
  reverbProbability: number;
  rt60: [number, number];
  /** Direct-to-reverberant ratio range, dB. */
  drrDb: [number, number];
  bandProbability: number;
  resampleProbability: number;
  clipProbability: number;
  dcProbability: number;
}

export const DEFAULT_AUGMENT: AugmentOptions = {
  gainDb: 20,
  noiseProbability: 0.7,
  snrDb: [10, 40],
  reverbProbability: 0.5,
  rt60: [0.15, 0.8],
  drrDb: [0, 12],
  bandProbability: 0.5,
  resampleProbability: 0.5,
  clipProbability: 0.15,
  dcProbability: 0.2,
};

export interface Augmented {
  audio: AudioData;
  /** What was applied, in order (for logs and the sidecar). */
  chain: string[];
}

/** One random channel/room condition applied to (the mono mix of) an audio signal. */
export function augmentAudio(audio: AudioData, rng: Rng, options: Partial<AugmentOptions> = {}): Augmented {
  const o = { ...DEFAULT_AUGMENT, ...options };
  const chain: string[] = [];
  let fs = audio.sampleRate;
  let x: Float32Array =
    audio.channels.length === 1
      ? Float32Array.from(audio.channels[0])
      : audio.channels[0].map((_, i) => audio.channels.reduce((s, c) => s + c[i], 0) / audio.channels.length);
  // Draw every random choice in a fixed order so one option's probability does not shift the others.
  const uReverb = rng.next();
  const rt60 = rng.uniform(o.rt60[0], o.rt60[1]);
  const drr = rng.uniform(o.drrDb[0], o.drrDb[1]);
  const reverbRng = rng.fork('reverb');
  const uBand = rng.next();
  const band = rng.int(3);
  const bandF = rng.next();
  const uNoise = rng.next();
  const snr = rng.uniform(o.snrDb[0], o.snrDb[1]);
  const colour = (['white', 'pink', 'brown'] as const)[rng.int(3)];
  const noiseRng = rng.fork('noise');
  const uRate = rng.next();
  const rate = AUGMENT_RATES[rng.int(AUGMENT_RATES.length)];
  const gain = rng.uniform(-o.gainDb, o.gainDb);
  const uClip = rng.next();
  const overdrive = rng.uniform(1.1, 2);
  const uDc = rng.next();
  const dc = rng.uniform(-0.05, 0.05);

  if (uReverb < o.reverbProbability) {
    x = schroederReverb(x, fs, rt60, drr, reverbRng);
    chain.push(`reverb rt60 ${rt60.toFixed(2)} s drr ${drr.toFixed(1)} dB`);
  }
  if (uBand < o.bandProbability) {
    if (band === 0) {
      x = butterworth(butterworth(x, fs, 300, 'highpass'), fs, 3400, 'lowpass');
      chain.push('telephone band 300-3400 Hz');
    } else if (band === 1) {
      const fc = 3500 + 4500 * bandF;
      x = butterworth(x, fs, fc, 'lowpass');
      chain.push(`low-pass ${Math.round(fc)} Hz`);
    } else {
      const fc = 100 + 300 * bandF;
      x = butterworth(x, fs, fc, 'highpass', 2);
      chain.push(`high-pass ${Math.round(fc)} Hz`);
    }
  }
  if (uNoise < o.noiseProbability) {
    x = addNoise(x, fs, snr, colour, noiseRng);
    chain.push(`${colour} noise ${snr.toFixed(1)} dB SNR`);
  }
  if (uRate < o.resampleProbability && rate !== fs) {
    x = resampleAudio(x, fs, rate);
    chain.push(`resample ${fs} -> ${rate} Hz`);
    fs = rate;
  }
  x = applyGain(x, gain);
  chain.push(`gain ${gain.toFixed(1)} dB`);
  if (uClip < o.clipProbability) {
    let peak = 0;
    for (const v of x) peak = Math.max(peak, Math.abs(v));
    if (peak > 0) {
      x = clip(applyGain(x, 20 * Math.log10(overdrive / peak)), 1);
      chain.push(`clipped (peak driven to ${overdrive.toFixed(2)} x full scale)`);
    }
  }
  if (uDc < o.dcProbability) {
    x = x.map((v) => v + dc);
    chain.push(`dc ${dc.toFixed(3)}`);
  }
  return { audio: { sampleRate: fs, channels: [x] }, chain };
}

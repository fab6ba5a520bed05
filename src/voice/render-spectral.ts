/**
 * A second way to voice a phone score, built unlike render-voice.ts's source-filter cascade so that
 * a phone model trained on both does not learn one synthesizer's fingerprints: "deterministic plus
 * stochastic" spectral modelling synthesis (Serra & Smith 1990).
 * - Voicing is a bank of sinusoids at the harmonics of F0 (additive synthesis), each at the level a
 *   spectral envelope gives it: a source roll-off of `tiltDbPerOct` dB per octave above F0, an extra
 *   `h1BoostDb` on the first harmonic (lax and breathy voices), and a parallel formant envelope
 *   (Holmes 1983: one resonance per formant, each with its own level) instead of a cascade.
 * - Noise (h, breathiness, nareal friction) is white noise shaped frame by frame in the frequency
 *   domain (short-time Fourier synthesis, Hann windows at 75% overlap): h and breath by the same
 *   parallel envelope with widened bandwidths and their own tilt, `ne` by the voice's nareal
 *   resonances.
 * - Clicks and plosive releases are decaying noise bursts, each shaped by one Gaussian band.
 * - The recording chain is the voice's (gain, band limit, noise floor, soft clipping).
 * The score is read by the same control tracks as the cascade (render-voice.ts voiceControls), so
 * the phone labels mean the same sounds; only the rendering differs. Core code: seeded through
 * the Rng, no DOM or Node.
 */
import { RealFft } from '../analysis/fft.ts';
import { cos, sin } from '../core/portable-math.ts';
import type { Rng } from '../core/prng.ts';
import {
  bandLimitAndClip,
  generatedF0Frames,
  type RenderedVoice,
  type VoiceScore,
  voiceControls,
} from './render-voice.ts';
import type { Voice } from './voice.ts';

/** The spectral renderer's own speaker traits (drawn per speaker by whoever makes the voice). */
export interface SpectralTraits {
  /** Roll-off of the harmonics above F0 (dB per octave; modal voices about 12). */
  tiltDbPerOct: number;
  /** Extra level of the first harmonic (dB). */
  h1BoostDb: number;
  /** Levels of the F1, F2, F3 resonances in the parallel envelope (dB). */
  formantDb: [number, number, number];
  /** Slope of the h and breath noise above 1 kHz (dB per octave). */
  noiseTiltDbPerOct: number;
  /** Bandwidth factor of the formants in the noise envelope (an open glottis damps the tract). */
  noiseBandwidthScale: number;
  /** Level of the voicing relative to the aspiration (dB), on top of the voice's levels. */
  voicingDb: number;
}

export const DEFAULT_SPECTRAL_TRAITS: SpectralTraits = {
  tiltDbPerOct: 12,
  h1BoostDb: 0,
  formantDb: [0, -6, -12],
  noiseTiltDbPerOct: 0,
  noiseBandwidthScale: 2,
  voicingDb: 0,
};

/** Highest harmonic or noise frequency rendered (Hz): the log-mel analysis stops at 8 kHz. */
const TOP_HZ = 9000;

const dbLin = (db: number) => 10 ** (db / 20);

/**
 * Output scale of the harmonics and of the shaped noise, set so that a vowel and an h of the same
 * loudness come out at about the cascade's levels (median over family voices).
 */
const VOICING_SCALE = 0.6;
const NOISE_SCALE = 0.3;
const BURST_SCALE = 1.5;

/** |H(f)| of a two-pole resonance at F (bandwidth B), 1 at 0 Hz and about F / B at its peak. */
function resonance(f: number, F: number, B: number): number {
  const x = 1 - (f * f) / (F * F);
  const y = (f * B) / (F * F);
  return 1 / Math.sqrt(x * x + y * y);
}

/** The parallel envelope at f for control frame k (formants F1-F3, B1-B3 in fm[6k..]). */
function envelope(f: number, fm: Float64Array, k: number, gains: Float64Array, bwScale: number): number {
  const o = k * 6;
  let e = 0;
  for (let j = 0; j < 3; j++) e += gains[j] * resonance(f, fm[o + j], fm[o + 3 + j] * bwScale);
  return e;
}

/** Renders the score's phones with the voice and the spectral traits; `rng` drives every noise. */
export function renderSpectral(
  score: VoiceScore,
  voice: Voice,
  rng: Rng,
  traits: SpectralTraits = DEFAULT_SPECTRAL_TRAITS,
): RenderedVoice {
  const fs = voice.recording.sampleRate;
  const ctl = voiceControls(score, voice);
  const { cr, nCtl, av, ah, an, f0, fm } = ctl;
  const nS = Math.round(score.duration * fs);
  const out = new Float64Array(nS);
  const top = Math.min(TOP_HZ, 0.45 * fs);
  const gains = Float64Array.from(traits.formantDb, dbLin);
  const voicing = dbLin(traits.voicingDb);
  const { jitter, shimmer, breathiness } = voice.source;
  const ctlAt = (s: number) => Math.min(nCtl - 1, Math.floor((s / fs) * cr));

  // Harmonics: one rotating phasor per harmonic, its level set per control frame and per glottal
  // period (jitter and shimmer redrawn each period, as the cascade's source does).
  const maxK = Math.max(1, Math.floor(top / 60));
  const re = new Float64Array(maxK);
  const im = new Float64Array(maxK);
  const amp = new Float64Array(maxK);
  const cw = new Float64Array(maxK);
  const sw = new Float64Array(maxK);
  let nK = 0;
  let period = 0;
  let periodScale = 1;
  let ampScale = 1;
  let k0 = -1;
  const setFrame = (k: number) => {
    const F0 = f0[k] * periodScale;
    nK = Math.min(maxK, Math.floor(top / F0));
    for (let h = 0; h < nK; h++) {
      const fh = (h + 1) * F0;
      const w = (2 * Math.PI * fh) / fs;
      cw[h] = cos(w);
      sw[h] = sin(w);
      const src = dbLin(-traits.tiltDbPerOct * Math.log2(h + 1) + (h === 0 ? traits.h1BoostDb : 0));
      amp[h] = src * envelope(fh, fm, k, gains, 1);
    }
  };
  for (let h = 0; h < maxK; h++) re[h] = 1;
  for (let s = 0; s < nS; s++) {
    const k = ctlAt(s);
    const a = av[k] * voicing;
    if (k !== k0) {
      k0 = k;
      setFrame(k);
    }
    period += (f0[k] * periodScale) / fs;
    if (period >= 1) {
      period -= 1;
      periodScale = 1 / (1 + jitter * rng.normal());
      ampScale = Math.max(0.2, 1 + shimmer * rng.normal());
      setFrame(k);
    }
    if (a <= 1e-7) continue;
    let y = 0;
    for (let h = 0; h < nK; h++) {
      const r = re[h] * cw[h] - im[h] * sw[h];
      const i = re[h] * sw[h] + im[h] * cw[h];
      re[h] = r;
      im[h] = i;
      y += amp[h] * i;
    }
    out[s] = a * ampScale * y * VOICING_SCALE;
    // Keep the phasors on the unit circle (rounding drifts their length).
    if ((s & 1023) === 0)
      for (let h = 0; h < nK; h++) {
        const m = Math.sqrt(re[h] * re[h] + im[h] * im[h]);
        re[h] /= m;
        im[h] /= m;
      }
  }

  // Noise: Hann-windowed frames of shaped white noise at 75% overlap.
  const N = fs <= 24000 ? 256 : 512;
  const hop = N / 4;
  const fft = new RealFft(N);
  const half = N / 2;
  const win = Float64Array.from({ length: N }, (_, i) => 0.5 - 0.5 * Math.cos((2 * Math.PI * i) / N));
  const nRe = new Float64Array(half + 1);
  const nIm = new Float64Array(half + 1);
  const frame = new Float64Array(N);
  // The inverse FFT of unit-variance bins has variance 2 / N per sample; the windows' squares sum to 1.5.
  const noiseScale = NOISE_SCALE * Math.sqrt(N / 2 / 1.5);
  // Per bin, what no control frame changes: the h noise's tilt and the nareal resonances' spectrum.
  const tilt = new Float64Array(half + 1);
  const narealSpectrum = new Float64Array(half + 1);
  for (let j = 1; j <= half; j++) {
    const f = (j * fs) / N;
    tilt[j] = f > 1000 ? dbLin(traits.noiseTiltDbPerOct * Math.log2(f / 1000)) : 1;
    let ne = 0;
    for (const r of voice.frication.nareal)
      ne += r.gain * resonance(f, Math.min(r.freqHz, 0.45 * fs), r.bandwidthHz);
    narealSpectrum[j] = ne;
  }
  for (let start = -N; start < nS; start += hop) {
    const k = ctlAt(Math.max(0, Math.min(nS - 1, start + half)));
    const h = ah[k];
    const b = av[k] * breathiness * voicing;
    const nz = an[k];
    if (h + b + nz <= 1e-7) continue;
    for (let j = 0; j <= half; j++) {
      const f = (j * fs) / N;
      if (f > top || j === 0) {
        nRe[j] = 0;
        nIm[j] = 0;
        continue;
      }
      let e = 0;
      if (h + b > 0) e += (h + b) * tilt[j] * envelope(f, fm, k, gains, traits.noiseBandwidthScale);
      if (nz > 0) e += nz * narealSpectrum[j];
      nRe[j] = e * rng.normal();
      nIm[j] = j === half ? 0 : e * rng.normal();
    }
    fft.inverse(nRe, nIm, frame);
    for (let i = 0; i < N; i++) {
      const s = start + i;
      if (s >= 0 && s < nS) out[s] += frame[i] * win[i] * noiseScale;
    }
  }
  // Bursts: decaying noise in one Gaussian band around the burst's resonance.
  for (const bu of ctl.bursts) {
    const len = Math.round(bu.decayS * 8 * fs);
    const fc = ctl.fHz(bu.freq);
    const sigma = Math.max(200, bu.bw);
    // A band of noise as a sum of random-phase sinusoids, 100 Hz apart, Gaussian-weighted around fc.
    const comps: { w: number; g: number; p: number }[] = [];
    for (let f = Math.max(100, fc - 2.5 * sigma); f <= Math.min(top, fc + 2.5 * sigma); f += 100)
      comps.push({
        w: (2 * Math.PI * f) / fs,
        g: Math.exp(-0.5 * ((f - fc) / sigma) ** 2),
        p: 2 * Math.PI * rng.next(),
      });
    const norm = 1 / Math.sqrt(Math.max(1, comps.length));
    for (let i = 0; i < len && bu.sample + i < nS; i++) {
      if (bu.sample + i < 0) continue;
      const e = Math.exp(-i / (bu.decayS * fs));
      let y = 0;
      for (const c of comps) y += c.g * sin(c.w * i + c.p);
      out[bu.sample + i] += y * norm * e * bu.amp * voice.bursts.gain * BURST_SCALE;
    }
  }

  // The recording chain: gain and noise floor, then the voice's band limit and soft clipping.
  const rec = voice.recording;
  const samples = new Float32Array(nS);
  const floor = dbLin(rec.noiseFloorDb) * Math.sqrt(3);
  for (let s = 0; s < nS; s++) samples[s] = out[s] * rec.outputGain + floor * (2 * rng.next() - 1);
  bandLimitAndClip(samples, voice);
  return { sampleRate: fs, samples, f0Frames: generatedF0Frames(score, voice, ctl) };
}

/**
 * renderLaughAudio: the sound of a planned laugh (plan-laugh.ts) through the laughter voice (src/voice).
 * The plan's phones become the voice's score; its pitch contour is rendered as is; its energy contour
 * becomes the expiratory drive (the amplitude inside each exhaled phone, relative to the phone's
 * loudest frame) and each phone's loudness (its loudest frame, relative to the laugh's). The voice's
 * level differences between sound classes and its spectra make the measured energy differ from the
 * plan by some dB, so the rendering is then calibrated against the plan: Praat's intensity of the
 * output (extractFeatures' measure less its mean subtraction, CALIBRATION_INTENSITY) is compared with
 * the planned energy frame by frame and the difference applied as a smooth gain, twice (the 64 ms analysis window spreads each correction,
 * so one pass does not settle it: median error 0.08 dB after one pass, 0.05 after two, 0.03 after three;
 * p90 2.0 dB after one, 1.0 after two; each pass about 5 ms of CPU for 5 s at 44.1 kHz in JS, 1.5-3 ms in
 * the voice's WebAssembly kernel, voice-kernel.ts, which computes the same bits).
 */
import { dbToGrid } from '../analysis/features.ts';
import {
  IntensityWindow,
  intensityDb,
  intensityFrames,
  praatIntensity,
} from '../analysis/praat-intensity.ts';
import type { Phone } from '../core/phonemes.ts';
import { pow } from '../core/portable-math.ts';
import { Rng } from '../core/prng.ts';
import type { AudioData } from '../core/types.ts';
import { renderVoice, type ScorePhone, type Voice, type VoiceScore, withVoice } from '../voice/index.ts';
import { kernelCalibrate } from '../voice/voice-kernel.ts';
import { resolveLaughVoice } from './laugh-voices.ts';
import type { LaughPlan } from './plan-laugh.ts';

export interface RenderLaughOptions {
  /** Output rate (Hz); default the voice's. */
  sampleRate?: number;
  /** A registry id (laugh-voices.ts) or a Voice; default 'default'. */
  voice?: string | Voice;
  /** Default: the plan's seed. */
  seed?: number;
  /** Calibration passes against the planned energy (default 2; 0 = the voice's own levels). */
  calibrationPasses?: number;
}

export interface RenderedLaugh {
  audio: AudioData;
  /** The F0 the voice generated at the plan's fps (0 = unvoiced). */
  f0Frames: Float64Array;
}

const NUCLEI: ReadonlySet<Phone> = new Set(['a', 'e', 'ic', 'o', 'grunt', 'cackle', 'nasal']);
/** The drive's control rate (Hz), as the simulator's respiration. */
const CONTROL_RATE = 1000;
/** Loudness range of the score: wide, so that the planned energy (not the voice's 30 dB) sets the level. */
const SCORE_RANGE_DB = 60;
const MAX_CORRECTION_DB = 24;
/**
 * The calibration's measure: Praat's intensity without its mean subtraction, half the work per frame.
 * The voice has no DC to remove (its pulses are the glottal flow's derivative, its noise pre-emphasised),
 * and the round trip through extractFeatures (which subtracts the mean) comes out the same: median
 * |error| 0.046 dB, p90 1.0 dB on 24 plans, with or without it.
 */
const CALIBRATION_INTENSITY = (fps: number) => ({ timeStep: 1 / fps, subtractMean: false });

/** Airflow of a planned phone: h before a vowel is exhaled, a friction not leading into one inhaled. */
function airflowOf(label: Phone, next: Phone | undefined): ScorePhone['airflow'] {
  if (label === 'sil' || label === 'click') return 'none';
  if (label === 'fricative' || label === 'ne') return next && NUCLEI.has(next) ? 'exhale' : 'inhale';
  return 'exhale';
}

function planToScore(plan: LaughPlan): VoiceScore {
  const { fps, pitchHz, energyDb } = plan.features;
  const n = energyDb.length;
  let top = Number.NEGATIVE_INFINITY;
  for (let k = 0; k < n; k++) top = Math.max(top, energyDb[k]);
  const frame = (t: number) => Math.min(n - 1, Math.max(0, Math.round(t * fps)));
  const phones: ScorePhone[] = plan.phones.map((p, i) => {
    const a = frame(p.start);
    const b = Math.max(a, frame(p.end) - 1);
    let peak = Number.NEGATIVE_INFINITY;
    const voicedHz: number[] = [];
    for (let k = a; k <= b; k++) {
      peak = Math.max(peak, energyDb[k]);
      if (pitchHz[k] > 0) voicedHz.push(pitchHz[k]);
    }
    const f0: ScorePhone['f0'] = voicedHz.length
      ? [voicedHz[0], voicedHz[voicedHz.length >> 1], voicedHz[voicedHz.length - 1]]
      : [0, 0, 0];
    return {
      label: p.label,
      start: p.start,
      end: p.end,
      loudness: p.label === 'sil' ? 0 : Math.max(0, 1 + (peak - top) / SCORE_RANGE_DB),
      airflow: airflowOf(p.label, plan.phones[i + 1]?.label),
      f0,
    };
  });
  // The drive: each phone's amplitude relative to its loudest frame, times its loudness.
  const nCtl = Math.ceil(plan.duration * CONTROL_RATE) + 1;
  const exhale = new Float64Array(nCtl);
  let pi = 0;
  for (let i = 0; i < nCtl; i++) {
    const t = i / CONTROL_RATE;
    while (pi < phones.length - 1 && phones[pi].end <= t) pi++;
    const ph = phones[pi];
    const x = t * fps;
    const k = Math.min(n - 1, Math.floor(x));
    const e = k + 1 < n ? energyDb[k] + (x - k) * (energyDb[k + 1] - energyDb[k]) : energyDb[n - 1];
    const peakDb = top + (ph.loudness - 1) * SCORE_RANGE_DB;
    exhale[i] = ph.loudness * pow(10, Math.min(0, e - peakDb) / 20);
  }
  return {
    duration: plan.duration,
    phones,
    drive: { rate: CONTROL_RATE, exhale },
    pitch: { fps, hz: pitchHz },
  };
}

export function renderLaughAudio(plan: LaughPlan, options: RenderLaughOptions = {}): RenderedLaugh {
  let voice = resolveLaughVoice(options.voice);
  voice = withVoice(voice, {
    levels: { dynamicRangeDb: SCORE_RANGE_DB },
    ...(options.sampleRate === undefined ? {} : { recording: { sampleRate: options.sampleRate } }),
  });
  const rng = new Rng(options.seed ?? plan.seed).fork('voice');
  const rendered = renderVoice(planToScore(plan), voice, rng);
  const fs = rendered.sampleRate;
  const x = rendered.samples;
  const passes = options.calibrationPasses ?? 2;
  const target = plan.features.energyDb;
  const fps = plan.features.fps;
  const n = target.length;
  const gainDb = new Float64Array(n);
  // The gain of a pass from the measured intensity (dB on the plan's frames).
  const correction = (measured: Float64Array) => {
    for (let k = 0; k < n; k++)
      gainDb[k] = Math.min(MAX_CORRECTION_DB, Math.max(-MAX_CORRECTION_DB, target[k] - measured[k]));
    return gainDb;
  };
  if (passes > 0 && !calibrateInKernel(x, fs, fps, n, passes, correction)) {
    const buf = new Float64Array(x.length);
    for (let pass = 0; pass < passes; pass++) {
      buf.set(x);
      correction(dbToGrid(praatIntensity(buf, fs, CALIBRATION_INTENSITY(fps)), n, fps));
      applyGain(x, fs, gainDb, fps);
    }
  }
  return { audio: { sampleRate: fs, channels: [x] }, f0Frames: rendered.f0Frames };
}

/**
 * The calibration passes in the voice kernel (false when it cannot run): praatIntensity's window and
 * frame centres here, the kernel's weighted sums per frame, their logarithm and the gain here.
 */
function calibrateInKernel(
  x: Float32Array,
  fs: number,
  fps: number,
  n: number,
  passes: number,
  correction: (measured: Float64Array) => Float64Array,
): boolean {
  const win = new IntensityWindow(fs, CALIBRATION_INTENSITY(fps));
  const { t1, dt, centres } = intensityFrames(x.length, fs, win);
  const db = new Float64Array(centres.length);
  const track = { t1, dt, nFrames: centres.length, db };
  return kernelCalibrate(x, {
    fs,
    window: win,
    centres,
    nGain: n,
    fps,
    passes,
    gainOf: (meanSquares) => {
      for (let k = 0; k < db.length; k++) db[k] = intensityDb(meanSquares[k]);
      return linearGains(correction(dbToGrid(track, n, fps)));
    },
  });
}

const linearGains = (gainDb: Float64Array) => Float64Array.from(gainDb, (g) => pow(10, g / 20));

/** Multiplies by 10^(g/20), g linear between the frame times k / fps. */
function applyGain(x: Float32Array, fs: number, gainDb: Float64Array, fps: number): void {
  const n = gainDb.length;
  const lin = linearGains(gainDb);
  for (let s = 0; s < x.length; s++) {
    const u = (s / fs) * fps;
    const k = Math.floor(u);
    const g = k + 1 < n ? lin[k] + (u - k) * (lin[k + 1] - lin[k]) : lin[n - 1];
    x[s] *= g;
  }
}

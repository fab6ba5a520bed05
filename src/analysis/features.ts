import { FormatError } from '../core/errors.ts';
import { FPS } from '../core/streams.ts';
import type { AudioData, AudioFeatures } from '../core/types.ts';
import {
  DEFAULT_INTENSITY_PARAMS,
  IntensityWindow,
  type IntensityParams,
  type IntensityTrack,
  praatIntensity,
} from './praat-intensity.ts';
import { LAUGH_PITCH_CEILING, LAUGH_PITCH_FLOOR } from './laugh-pitch-range.ts';
import { type PitchParams, type PitchTrack, praatPitch, resolvePitchParams } from './praat-pitch.ts';

/**
 * The feature interface every consumer uses (training, synthesis, the page, the worker):
 * audio in, pitch (Hz) and energy (dB) at `fps` (125) frames per second on the motion grid
 * t_k = k / fps (frame 0 at t = 0), k = 0 .. round(duration * fps) - 1.
 *
 * Pitch is Praat's "To Pitch (ac)" (floor 75 Hz, ceiling 1000 Hz: laugh-pitch-range.ts; path finder included) and energy
 * Praat's "To Intensity" (minimum pitch 100 Hz, mean subtracted), both computed on Praat's own frame
 * grid with time step 1 / fps (algorithms.md 6.1-6.2; they match praat-parselmouth to ~1e-10), then
 * mapped to the motion grid (algorithms.md 6.4):
 * - UNVOICED POLICY: pitchHz is 0 where the frame is unvoiced (never NaN). A motion frame between two
 *   voiced Praat frames gets their linear interpolation; next to an unvoiced Praat frame it takes the
 *   nearest Praat frame (so voicing boundaries move by at most half a frame); before the first or
 *   after the last Praat pitch frame (the first and last 20 ms) it is unvoiced.
 * - energyDb is interpolated linearly and extended with the edge values outside Praat's intensity
 *   frames (the first and last 32 ms). Digital silence is -300 dB (Praat's floor). A sound shorter
 *   than one intensity window (64 ms) gets, at each frame, the intensity of the window clipped to the
 *   sound; shorter than one pitch window (40 ms), it is all unvoiced.
 * Input: mono or multichannel samples at 8-192 kHz; channels are averaged (mixToMono). Samples that
 * are NaN or infinite, rates outside 8-192 kHz and ragged channels are a FormatError.
 */
export interface FeatureOptions {
  fps?: number;
  pitchFloor?: number;
  pitchCeiling?: number;
  /** Other Praat pitch settings (defaults are Praat's). timeStep is always 1 / fps. */
  pitch?: Partial<Omit<PitchParams, 'timeStep' | 'pitchFloor' | 'pitchCeiling'>>;
  /** Praat intensity settings (minPitch 100, subtractMean true). timeStep is always 1 / fps. */
  intensity?: Partial<Omit<IntensityParams, 'timeStep'>>;
  /** Name used in error messages (a file name). */
  source?: string;
}

export const MIN_ANALYSIS_RATE = 8000;
export const MAX_ANALYSIS_RATE = 192000;

/** Average of the channels (Float32, as AudioData holds). */
export function mixToMono(audio: AudioData): Float32Array {
  const { channels } = audio;
  if (channels.length === 1) return channels[0];
  return Float32Array.from(mixToMono64(audio));
}

/**
 * Average of the channels in double precision (what the analysis uses), into `out` when given (e.g. a
 * Float64Array over a SharedArrayBuffer for the parallel path; it must be zero-filled and long enough).
 */
export function mixToMono64<B extends ArrayBufferLike = ArrayBuffer>(
  audio: AudioData,
  out: Float64Array<B> = new Float64Array(audio.channels[0].length) as Float64Array<B>,
): Float64Array<B> {
  const { channels } = audio;
  const n = channels[0].length;
  if (channels.length === 1) {
    out.set(channels[0]);
    return out;
  }
  for (const ch of channels) for (let i = 0; i < n; i++) out[i] += ch[i];
  const inv = 1 / channels.length;
  for (let i = 0; i < n; i++) out[i] *= inv;
  return out;
}

/** Checks what the analysis needs; throws FormatError naming the place otherwise. */
export function validateAudio(audio: AudioData, source = 'audio'): void {
  const fs = audio.sampleRate;
  if (!Number.isFinite(fs) || fs < MIN_ANALYSIS_RATE || fs > MAX_ANALYSIS_RATE)
    throw new FormatError(
      source,
      'sampleRate',
      `a sampling rate from ${MIN_ANALYSIS_RATE} to ${MAX_ANALYSIS_RATE} Hz`,
      String(fs),
    );
  if (audio.channels.length === 0) throw new FormatError(source, 'channels', 'at least one channel', '0');
  const n = audio.channels[0].length;
  audio.channels.forEach((ch, c) => {
    if (ch.length !== n)
      throw new FormatError(source, `channel ${c}`, `${n} samples like channel 0`, `${ch.length}`);
    for (let i = 0; i < ch.length; i++)
      if (!Number.isFinite(ch[i]))
        throw new FormatError(
          source,
          `channel ${c}, sample ${i} (t = ${(i / fs).toFixed(6)} s)`,
          'a finite sample value',
          String(ch[i]),
        );
  });
}

/** Praat-grid tracks and the motion-grid features of one sound. */
export interface AudioAnalysis {
  sampleRate: number;
  /** Duration (s) = samples / sampleRate. */
  duration: number;
  pitch: PitchTrack;
  intensity: IntensityTrack;
  features: AudioFeatures;
  /**
   * The validated signal, channels averaged (mixToMono64): what later steps (the transcription)
   * read instead of checking and mixing the audio again.
   */
  mono: Float64Array;
  /** The Praat settings the tracks were made with, every default filled in. */
  settings: AnalysisSettings;
}

export interface AnalysisSettings {
  pitch: PitchParams;
  intensity: IntensityParams;
}

/** The settings analyseAudio uses for these options (pitch range from laugh-pitch-range.ts). */
export function analysisSettings(options: FeatureOptions = {}): AnalysisSettings {
  const dt = 1 / (options.fps ?? FPS);
  return {
    pitch: resolvePitchParams({
      ...options.pitch,
      timeStep: dt,
      pitchFloor: options.pitchFloor ?? LAUGH_PITCH_FLOOR,
      pitchCeiling: options.pitchCeiling ?? LAUGH_PITCH_CEILING,
    }),
    intensity: { ...DEFAULT_INTENSITY_PARAMS, ...options.intensity, timeStep: dt },
  };
}

export function analyseAudio(audio: AudioData, options: FeatureOptions = {}): AudioAnalysis {
  const source = options.source ?? 'audio';
  validateAudio(audio, source);
  const fps = options.fps ?? FPS;
  if (!(fps > 0)) throw new RangeError(`fps must be > 0, got ${fps}`);
  const fs = audio.sampleRate;
  const x = mixToMono64(audio);
  const settings = analysisSettings(options);
  const pitch = praatPitch(x, fs, settings.pitch);
  const intensity = praatIntensity(x, fs, settings.intensity);
  const nMotion = Math.max(0, Math.round((x.length / fs) * fps));
  const pitchHz = pitchToGrid(pitch, nMotion, fps);
  const energyDb =
    intensity.nFrames > 0
      ? dbToGrid(intensity, nMotion, fps)
      : shortSoundDb(x, fs, nMotion, fps, options.intensity ?? {});
  return {
    sampleRate: fs,
    duration: x.length / fs,
    pitch,
    intensity,
    features: { fps, pitchHz, energyDb },
    mono: x,
    settings,
  };
}

export function extractFeatures(audio: AudioData, options: FeatureOptions = {}): AudioFeatures {
  return analyseAudio(audio, options).features;
}

/** F0 on t_k = k / fps: linear within voiced runs, nearest frame at voicing boundaries, 0 outside. */
export function pitchToGrid(p: PitchTrack, n: number, fps: number): Float64Array {
  const out = new Float64Array(n);
  const { f0, t1, dt, nFrames } = p;
  for (let k = 0; k < n; k++) {
    const u = (k / fps - t1) / dt;
    const i = Math.floor(u);
    const frac = u - i;
    if (i < 0 || i >= nFrames || (i === nFrames - 1 && frac > 0)) {
      // Outside Praat's frames, except a time within rounding of the first or last frame.
      if (Math.abs(u) < 1e-9) out[k] = f0[0];
      else if (Math.abs(u - (nFrames - 1)) < 1e-9) out[k] = f0[nFrames - 1];
      continue;
    }
    if (frac === 0) {
      out[k] = f0[i];
      continue;
    }
    const a = f0[i];
    const b = f0[i + 1];
    if (a > 0 && b > 0) out[k] = a + frac * (b - a);
    else out[k] = frac < 0.5 ? a : b;
  }
  return out;
}

/** dB on t_k = k / fps: linear interpolation, edge values outside Praat's frames. */
export function dbToGrid(it: IntensityTrack, n: number, fps: number): Float64Array {
  const out = new Float64Array(n);
  const { db, t1, dt, nFrames } = it;
  for (let k = 0; k < n; k++) {
    const u = (k / fps - t1) / dt;
    if (u <= 0) out[k] = db[0];
    else if (u >= nFrames - 1) out[k] = db[nFrames - 1];
    else {
      const i = Math.floor(u);
      const frac = u - i;
      out[k] = db[i] + frac * (db[i + 1] - db[i]);
    }
  }
  return out;
}

function shortSoundDb(
  x: Float64Array,
  fs: number,
  n: number,
  fps: number,
  params: Partial<IntensityParams>,
): Float64Array {
  const out = new Float64Array(n);
  if (x.length === 0) return out.fill(-300);
  const win = new IntensityWindow(fs, params);
  for (let k = 0; k < n; k++) {
    const c = Math.min(x.length - 1, Math.max(0, Math.round((k / fps) * fs)));
    out[k] = win.frameDb(x, x.length, c);
  }
  return out;
}

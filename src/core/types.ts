import type { Intensity, Phone } from './phonemes.ts';

/** One pseudo-phoneme segment; times in seconds. `intensity` is null for silence. */
export interface PhoneSegment {
  label: Phone;
  intensity: Intensity | null;
  start: number;
  end: number;
}

/**
 * Head and torso rotations in degrees (convention in streams.ts), one Float64Array per stream,
 * all of the same length, sampled at `fps` starting at t = 0.
 */
export interface Motion {
  fps: number;
  /** [head_pitch, head_yaw, head_roll, torso_pitch, torso_yaw, torso_roll] */
  streams: Float64Array[];
}

/** Mono or multi-channel audio as float samples in [-1, 1]. */
export interface AudioData {
  sampleRate: number;
  /** One Float32Array per channel. */
  channels: Float32Array[];
}

/**
 * Acoustic features on the motion grid: frame k is at time k / fps.
 * pitchHz is 0 where the frame is unvoiced; energyDb is intensity in dB (Praat's definition).
 */
export interface AudioFeatures {
  fps: number;
  pitchHz: Float64Array;
  energyDb: Float64Array;
}

/** A corpus episode as read from disk. */
export interface Episode {
  subject: string;
  id: string;
  audio: AudioData;
  phones: PhoneSegment[];
  motion: Motion;
}

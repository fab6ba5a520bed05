/**
 * Input limits of every reader, in one place. Each is far above any real laughter recording (an
 * episode lasts seconds, a session minutes) and low enough that a small hostile file cannot make a
 * reader allocate gigabytes, run for minutes or exhaust the stack. A breach is a FormatError naming the
 * file, the place and the limit.
 */
import { FormatError } from '../core/errors.ts';

/** Longest recording any reader accepts (motion, audio, transcription), in seconds: one hour. */
export const MAX_DURATION_S = 3600;

/** Largest text file (BVH, motion CSV, TextGrid, JSON) in bytes or UTF-16 code units. */
export const MAX_TEXT_BYTES = 256 * 1024 * 1024;

/** Largest WAV file in bytes (an hour of 48 kHz stereo 32-bit float is 1.4 GB). */
export const MAX_WAV_BYTES = 2 * 1024 * 1024 * 1024 - 1;

/** Most frames a motion reader produces or reads (an hour at 250 fps). */
export const MAX_MOTION_FRAMES = MAX_DURATION_S * 250;

/** BVH hierarchy: most joints in all, and deepest nesting (rigs have ~100 joints, ~20 levels). */
export const MAX_BVH_JOINTS = 1024;
export const MAX_BVH_DEPTH = 256;

/** Largest magnitude of a motion value (angle in degrees, position, offset, time). */
export const MAX_ABS_VALUE = 1e9;

/** Most intervals or points in one TextGrid tier, and most tiers. */
export const MAX_TEXTGRID_ITEMS = 1_000_000;
export const MAX_TEXTGRID_TIERS = 1000;

/**
 * Bundle: the posture/shake moving-average window in frames (the trained value is 101, i.e. 0.8 s;
 * 10 s at 125 fps is the ceiling), and the largest bundle file.
 */
export const MAX_POSTURE_WINDOW = 1251;
/** Bundle frame rate ceiling (trained bundles run at 125 fps). */
export const MAX_BUNDLE_FPS = 1000;
export const MAX_BUNDLE_BYTES = 256 * 1024 * 1024;

/** Characters of a bad value shown in an error message. */
export const PREVIEW_CHARS = 80;

/** Refuses a text input larger than MAX_TEXT_BYTES before it is decoded or split. */
export function checkTextSize(input: Uint8Array | string, file: string): void {
  if (input.length > MAX_TEXT_BYTES) {
    throw new FormatError(
      file,
      'byte 0',
      `a file of at most ${MAX_TEXT_BYTES} bytes (input limit)`,
      `${input.length} ${typeof input === 'string' ? 'characters' : 'bytes'}`,
    );
  }
}

/** Refuses a recording longer than MAX_DURATION_S (what a reader would otherwise allocate for). */
export function checkDuration(seconds: number, file: string, where: string): void {
  if (!(seconds <= MAX_DURATION_S)) {
    throw new FormatError(
      file,
      where,
      `a duration of at most ${MAX_DURATION_S} s (input limit)`,
      `${Number.isFinite(seconds) ? seconds.toPrecision(6) : String(seconds)} s`,
    );
  }
}

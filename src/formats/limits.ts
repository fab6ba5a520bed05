/**
 * Input limits of every reader, in one place. Each is far above any real laughter recording (an
 * episode lasts seconds, a session minutes) and low enough that a small hostile file cannot make a
 * reader allocate gigabytes, run for minutes or exhaust the stack. A breach is a FormatError naming the
 * file, the place and the limit.
 */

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
export const MAX_BUNDLE_BYTES = 256 * 1024 * 1024;

/** Characters of a bad value shown in an error message. */
export const PREVIEW_CHARS = 80;

/** "a string of 1000 characters (limit 256)" style text for a size breach. */
export function overLimit(what: string, size: number, limit: number): string {
  return `${what} of ${size} (limit ${limit})`;
}

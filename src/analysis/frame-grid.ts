/**
 * Praat's short-term analysis grid (algorithms.md 6.1 step 2): as many frames of step dt as fit a
 * window of `windowDuration` inside the sound, centred symmetrically on it.
 * Samples are at x1 + i dx (0-based i), dx = 1 / fs, x1 = dx / 2 for a sound starting at t = 0.
 */
export interface FrameGrid {
  nFrames: number;
  /** Time of frame 0 (s). */
  t1: number;
  dt: number;
}

export function shortTermGrid(
  nSamples: number,
  fs: number,
  windowDuration: number,
  dt: number,
  x1?: number,
): FrameGrid {
  const dx = 1 / fs;
  const start = x1 ?? 0.5 * dx;
  const duration = dx * nSamples;
  if (!(windowDuration <= duration)) return { nFrames: 0, t1: start - 0.5 * dx + 0.5 * duration, dt };
  const nFrames = Math.floor((duration - windowDuration) / dt) + 1;
  const mid = start - 0.5 * dx + 0.5 * duration;
  return { nFrames, t1: mid - 0.5 * (nFrames * dt) + 0.5 * dt, dt };
}

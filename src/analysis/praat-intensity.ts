import { log10 } from '../core/portable-math.ts';
import { besselI0AS } from './bessel.ts';
import { shortTermGrid } from './frame-grid.ts';
import { interleavedSum } from './interleaved-sum.ts';

/**
 * Praat's "To Intensity" (algorithms.md 6.2): Kaiser-20 weighted mean square of the (mean-subtracted)
 * pressure over 6.4 / minPitch seconds, in dB re (2e-5 Pa)^2; samples are pascals (full scale = 1).
 */
export interface IntensityParams {
  minPitch: number;
  timeStep: number;
  subtractMean: boolean;
}

export const DEFAULT_INTENSITY_PARAMS: Readonly<IntensityParams> = Object.freeze({
  minPitch: 100,
  timeStep: 0.008,
  subtractMean: true,
});

/** Intensity on Praat's grid t_k = t1 + k dt. */
export interface IntensityTrack {
  t1: number;
  dt: number;
  nFrames: number;
  /** dB; -300 where the mean square is below 4e-40 (digital silence). */
  db: Float64Array;
}

/** Window weights and sizes for a sampling rate; shared by the offline and streaming versions. */
export class IntensityWindow {
  readonly params: IntensityParams;
  /** Half window in samples: the window has 2 half + 1 weights. */
  readonly half: number;
  readonly weights: Float64Array;
  readonly windowDuration: number;
  /** Sum of the weights, in index order. */
  readonly weightSum: number;

  constructor(fs: number, params: Partial<IntensityParams> = {}) {
    const p = { ...DEFAULT_INTENSITY_PARAMS, ...params };
    if (!(p.minPitch > 0) || !(p.timeStep > 0))
      throw new RangeError(
        `intensity parameters: need minPitch > 0 and timeStep > 0, got ${JSON.stringify(p)}`,
      );
    this.params = p;
    const dx = 1 / fs;
    // Half of the physical window, computed as 0.5 * (6.4 / minPitch): 3.2 / minPitch can differ by
    // one ulp, which flips floor() at rates where fs * 0.032 is an integer (8, 16, 32, 48 kHz).
    this.windowDuration = 6.4 / p.minPitch;
    const halfDuration = 0.5 * this.windowDuration;
    this.half = Math.floor(halfDuration / dx);
    this.weights = new Float64Array(2 * this.half + 1);
    const beta = 2 * Math.PI * Math.PI + 0.5;
    for (let i = -this.half; i <= this.half; i++) {
      const u = (i * dx) / halfDuration;
      // At |u| = 1 (when fs * 3.2 / minPitch is an integer) the weight is I0(0) = 1, not 0.
      this.weights[i + this.half] = besselI0AS(beta * Math.sqrt(Math.max(0, 1 - u * u)));
    }
    let sw = 0;
    for (let i = 0; i < this.weights.length; i++) sw += this.weights[i];
    this.weightSum = sw;
  }

  /** dB of the frame centred on sample `centre0` (0-based) of x, window clipped to [0, n - 1]. */
  frameDb(x: Float64Array, n: number, centre0: number): number {
    const { half, weights } = this;
    let lo = centre0 - half;
    let hi = centre0 + half;
    if (lo < 0) lo = 0;
    if (hi > n - 1) hi = n - 1;
    // Sums in four interleaved parts (independent additions instead of one serial chain).
    let mean = 0;
    if (this.params.subtractMean) {
      mean = interleavedSum(x, lo, hi) / (hi - lo + 1);
    }
    const off = half - centre0;
    let a0 = 0;
    let a1 = 0;
    let a2 = 0;
    let a3 = 0;
    let i = lo;
    for (; i + 3 <= hi; i += 4) {
      const p0 = x[i] - mean;
      const p1 = x[i + 1] - mean;
      const p2 = x[i + 2] - mean;
      const p3 = x[i + 3] - mean;
      a0 += p0 * p0 * weights[i + off];
      a1 += p1 * p1 * weights[i + 1 + off];
      a2 += p2 * p2 * weights[i + 2 + off];
      a3 += p3 * p3 * weights[i + 3 + off];
    }
    for (; i <= hi; i++) {
      const p = x[i] - mean;
      a0 += p * p * weights[i + off];
    }
    const sxw = a0 + a1 + (a2 + a3);
    // The weights' sum: the whole window's (precomputed) unless the window is clipped.
    let sw = this.weightSum;
    if (lo !== centre0 - half || hi !== centre0 + half) {
      sw = 0;
      for (let j = lo; j <= hi; j++) sw += weights[j + off];
    }
    return intensityDb(sxw / sw / 4e-10);
  }
}

/** Praat's dB of an intensity (a weighted mean square / 4e-10): -300 for digital silence. */
export function intensityDb(intensity: number): number {
  return intensity < 1e-30 ? -300 : 10 * log10(intensity);
}

/** praatIntensity's frames on n samples: the first frame's time, the step and each frame's centre sample (0-based). */
export function intensityFrames(
  n: number,
  fs: number,
  win: IntensityWindow,
): { t1: number; dt: number; centres: Int32Array } {
  const dt = win.params.timeStep;
  const grid = shortTermGrid(n, fs, win.windowDuration, dt);
  const centres = new Int32Array(grid.nFrames);
  const dx = 1 / fs;
  const x1 = 0.5 * dx;
  for (let k = 0; k < grid.nFrames; k++) {
    const t = grid.t1 + k * dt;
    centres[k] = Math.round((t - x1) / dx + 1) - 1;
  }
  return { t1: grid.t1, dt, centres };
}

/** Praat's "To Intensity" on a whole mono sound; shorter than 6.4 / minPitch s gives zero frames. */
export function praatIntensity(
  samples: ArrayLike<number>,
  fs: number,
  params: Partial<IntensityParams> = {},
): IntensityTrack {
  const x = samples instanceof Float64Array ? samples : Float64Array.from(samples);
  const win = new IntensityWindow(fs, params);
  const { t1, dt, centres } = intensityFrames(x.length, fs, win);
  const db = new Float64Array(centres.length);
  for (let k = 0; k < centres.length; k++) db[k] = win.frameDb(x, x.length, centres[k]);
  return { t1, dt, nFrames: centres.length, db };
}

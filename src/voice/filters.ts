/** The small filters of the source-filter voice. */

import { cos, exp, sin } from '../core/portable-math.ts';

/**
 * Coefficients [A, B, C] of a Klatt (1980) two-pole resonator y[n] = A x[n] + B y[n-1] + C y[n-2]
 * at centre f and bandwidth bw (Hz), unit gain at DC, written at out[o..o+2].
 */
export function resonatorCoefs(f: number, bw: number, fs: number, out: Float64Array, o: number): void {
  const c = -exp((-2 * Math.PI * bw) / fs);
  const b = 2 * exp((-Math.PI * bw) / fs) * cos((2 * Math.PI * f) / fs);
  out[o] = 1 - b - c;
  out[o + 1] = b;
  out[o + 2] = c;
}

/**
 * In-place 2nd-order Butterworth high- or low-pass (RBJ Audio EQ Cookbook biquad, Q = 1/sqrt 2),
 * a recording chain's band limit.
 */
export function butterworth2(x: Float32Array, fs: number, cutoffHz: number, kind: 'high' | 'low'): void {
  const w = (2 * Math.PI * Math.min(cutoffHz, 0.49 * fs)) / fs;
  const alpha = sin(w) / Math.SQRT2;
  const cw = cos(w);
  const a0 = 1 + alpha;
  const b1 = (kind === 'low' ? 1 - cw : -(1 + cw)) / a0;
  const b0 = (kind === 'low' ? (1 - cw) / 2 : (1 + cw) / 2) / a0;
  const b2 = b0;
  const a1 = (-2 * cw) / a0;
  const a2 = (1 - alpha) / a0;
  let x1 = 0;
  let x2 = 0;
  let y1 = 0;
  let y2 = 0;
  for (let n = 0; n < x.length; n++) {
    const x0 = x[n];
    const y0 = b0 * x0 + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
    x2 = x1;
    x1 = x0;
    y2 = y1;
    y1 = y0;
    x[n] = y0;
  }
}

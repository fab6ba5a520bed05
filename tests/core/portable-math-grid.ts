/**
 * Arguments over every range the portable functions branch on, and the bit digest of their results:
 * the same code in Node and in the page (tests/planner/browser-page), so the digests must agree.
 */
import * as pm from '../../src/core/portable-math.ts';
import { bitsDigest } from '../synthesis/bits-digest.ts';

/** n arguments per range, from a fixed LCG (no Rng: the grid must not depend on what it tests). */
export function argumentGrid(n: number): Float64Array {
  const ranges: [number, number][] = [
    [-1e-9, 1e-9],
    [-1, 1],
    [-40, 40],
    [-800, 800],
    [0, 1e4],
    [-1e7, 1e7],
    [-1e300, 1e300],
    [0.999, 1.001],
  ];
  let s = 12345;
  const out = new Float64Array(n * ranges.length);
  let i = 0;
  for (const [lo, hi] of ranges)
    for (let k = 0; k < n; k++) {
      s = (Math.imul(s, 1664525) + 1013904223) >>> 0;
      out[i++] = lo + (hi - lo) * (s / 4294967296);
    }
  return out;
}

export const UNARY = {
  exp: pm.exp,
  log: pm.log,
  log10: pm.log10,
  expm1: pm.expm1,
  tanh: pm.tanh,
  sin: pm.sin,
  cos: pm.cos,
};

/** Digest per function of its results on the grid (log and log10 of |x|; pow of (|x|, x / 100)). */
export function portableMathDigests(n: number): Record<string, string> {
  const xs = argumentGrid(n);
  const out: Record<string, string> = {};
  const y = new Float64Array(xs.length);
  for (const [name, f] of Object.entries(UNARY)) {
    const positive = name.startsWith('log');
    for (let i = 0; i < xs.length; i++) y[i] = f(positive ? Math.abs(xs[i]) : xs[i]);
    out[name] = bitsDigest([y]);
  }
  for (let i = 0; i < xs.length; i++) y[i] = pm.pow(Math.abs(xs[i]), xs[(i * 7) % xs.length] / 100);
  out.pow = bitsDigest([y]);
  return out;
}

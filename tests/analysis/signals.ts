/** Test signals for the analysis tests (seeded; no Math.random). */
import { Rng } from '../../src/core/prng.ts';

/** Harmonic complex at f0 (optionally with vibrato), 6 harmonics with 1/h amplitudes, peak ~amp. */
export function harmonic(fs: number, seconds: number, f0: number, amp = 0.5, vibrato = 0): Float64Array {
  const n = Math.round(seconds * fs);
  const x = new Float64Array(n);
  let ph = 0;
  for (let i = 0; i < n; i++) {
    const f = f0 * (1 + vibrato * Math.sin((2 * Math.PI * 5 * i) / fs));
    ph += (2 * Math.PI * f) / fs;
    let s = 0;
    for (let h = 1; h <= 6; h++) if (h * f0 < fs / 2) s += Math.sin(h * ph) / h;
    x[i] = (amp / 1.8) * s;
  }
  return x;
}

export function noise(n: number, sd: number, seed = 1): Float64Array {
  const rng = new Rng(seed);
  const x = new Float64Array(n);
  for (let i = 0; i < n; i++) x[i] = sd * rng.normal();
  return x;
}

export function median(values: ArrayLike<number>): number {
  const a = Array.from(values).sort((p, q) => p - q);
  return a.length === 0 ? Number.NaN : a[Math.floor(a.length / 2)];
}

export function voiced(f0: ArrayLike<number>): number[] {
  return Array.from(f0).filter((f) => f > 0);
}

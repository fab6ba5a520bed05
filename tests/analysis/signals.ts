/** Test signals for the analysis tests (seeded; no Math.random). */
import { Rng } from '../../src/core/prng.ts';
import type { AudioData } from '../../src/core/types.ts';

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

/** Pink noise (Paul Kellett's refined filter on seeded white noise). */
export function pinkNoise(seconds: number, sampleRate: number, seed: number): AudioData {
  const r = new Rng(seed);
  const x = new Float32Array(Math.round(seconds * sampleRate));
  let [b0, b1, b2, b3, b4, b5, b6] = [0, 0, 0, 0, 0, 0, 0];
  for (let i = 0; i < x.length; i++) {
    const w = r.next() * 2 - 1;
    b0 = 0.99886 * b0 + w * 0.0555179;
    b1 = 0.99332 * b1 + w * 0.0750759;
    b2 = 0.969 * b2 + w * 0.153852;
    b3 = 0.8665 * b3 + w * 0.3104856;
    b4 = 0.55 * b4 + w * 0.5329522;
    b5 = -0.7616 * b5 - w * 0.016898;
    x[i] = 0.05 * (b0 + b1 + b2 + b3 + b4 + b5 + b6 + w * 0.5362);
    b6 = w * 0.115926;
  }
  return { sampleRate, channels: [x] };
}

/**
 * FFT of real sequences of length n = 2^k, 3 * 2^k or 5 * 2^k, computed as one complex FFT of half
 * the length (even samples as real part, odd samples as imaginary part) followed by the usual split
 * into the spectrum of the real sequence. The complex FFT is pow2-fft.ts (radix 4 on interleaved
 * [re, im] arrays); for 3 * 2^k and 5 * 2^k, three or five such FFTs of the stride-3 or stride-5 subsequences are
 * combined by one radix-3 or radix-5 pass, done together with the real split. Tables (bit reversal,
 * per-pass twiddles) are precomputed once per size and every buffer is reused, so a transform
 * allocates nothing. Used for the autocorrelations of Praat's pitch analysis (algorithms.md 6.1
 * steps 4-5, with the DCT of cosine-transform.ts), where the 3 * 2^k and 5 * 2^k sizes save work,
 * and by the log-mel front end of src/transcription.
 */
import { Pow2Fft } from './pow2-fft.ts';

const SIN60 = Math.sqrt(3) / 2;
// 5-point DFT constants: cos and sin of 2 pi / 5 and 4 pi / 5.
const C51 = Math.cos((2 * Math.PI) / 5);
const C52 = Math.cos((4 * Math.PI) / 5);
const S51 = Math.sin((2 * Math.PI) / 5);
const S52 = Math.sin((4 * Math.PI) / 5);

/**
 * X[j] and X[m - j] (0 <= j <= m/2) from Z[j] = (a, b) and Z[m - j] = (c, d), each written when its
 * index is <= kmax (as |X|^2 into outRe when `power`); j = 0 gives X[0] and X[m] from Z[0] alone.
 */
function emit(
  outRe: Float64Array,
  outIm: Float64Array,
  w: Float64Array,
  j: number,
  m: number,
  kmax: number,
  power: boolean,
  a: number,
  b: number,
  c: number,
  d: number,
): void {
  let r1: number;
  let i1: number;
  let r2: number;
  let i2: number;
  if (j === 0) {
    r1 = a + b;
    i1 = 0;
    r2 = a - b;
    i2 = 0;
  } else {
    const er = 0.5 * (a + c);
    const ei = 0.5 * (b - d);
    const or = 0.5 * (b + d);
    const oi = -0.5 * (a - c);
    const w1 = w[2 * j];
    const w2 = w[2 * j + 1];
    const pr = w1 * or - w2 * oi;
    const pi = w1 * oi + w2 * or;
    r1 = er + pr;
    i1 = ei + pi;
    r2 = er - pr;
    i2 = pi - ei;
  }
  const j2 = m - j;
  if (power) {
    outRe[j] = r1 * r1 + i1 * i1;
    outRe[j2] = r2 * r2 + i2 * i2;
    return;
  }
  if (j <= kmax) {
    outRe[j] = r1;
    outIm[j] = i1;
  }
  if (j2 <= kmax) {
    outRe[j2] = r2;
    outIm[j2] = i2;
  }
}

export class RealFft {
  readonly n: number;
  /** Complex size n / 2 = radix * 2^k. */
  private readonly m: number;
  /** 1, 3 or 5. */
  private readonly radix: number;
  private readonly sub: Pow2Fft;
  /** e^{-2 pi i k / n}, k <= m / 2, interleaved (the real-to-complex split's twiddles). */
  private readonly w: Float64Array;
  /** The complex FFT's result, interleaved, natural order. */
  private readonly z: Float64Array;
  /** For radix > 1: the sub-FFTs' results (interleaved, one after another). */
  private readonly s: Float64Array;
  /** Views of s, one per sub-FFT. */
  private readonly subs: Float64Array[] = [];
  /** W_m^(qk), q = 1..radix-1, k < m / radix, interleaved per k. */
  private readonly wq: Float64Array;
  /** One radix butterfly's outputs Z[k + sM], s < radix, for two groups (k and M - k). */
  private readonly g = new Float64Array(20);
  /** Zero-padded copy of input shorter than n (or not a Float64Array); interleaved input of inverse(). */
  private readonly pad: Float64Array;

  constructor(n: number) {
    const p2 = (v: number) => v >= 1 && (v & (v - 1)) === 0;
    const ok =
      Number.isInteger(n) &&
      n >= 4 &&
      (p2(n) || (n % 3 === 0 && p2(n / 3) && n >= 6) || (n % 5 === 0 && p2(n / 5) && n >= 10));
    if (!ok) throw new RangeError(`FFT size must be 2^k >= 4, 3 * 2^k >= 6 or 5 * 2^k >= 10, got ${n}`);
    this.n = n;
    const m = n >> 1;
    this.m = m;
    this.radix = p2(m) ? 1 : m % 3 === 0 ? 3 : 5;
    const R = this.radix;
    const M = m / R;
    this.sub = new Pow2Fft(M);
    const h = m >> 1;
    this.w = new Float64Array(2 * (h + 1));
    for (let k = 0; k <= h; k++) {
      this.w[2 * k] = Math.cos((2 * Math.PI * k) / n);
      this.w[2 * k + 1] = -Math.sin((2 * Math.PI * k) / n);
    }
    this.z = new Float64Array(2 * m);
    this.pad = new Float64Array(n);
    this.s = new Float64Array(R > 1 ? 2 * m : 0);
    for (let r = 0; r < (R > 1 ? R : 0); r++) this.subs.push(this.s.subarray(2 * M * r, 2 * M * (r + 1)));
    this.wq = new Float64Array(R > 1 ? 2 * (R - 1) * M : 0);
    for (let k = 0; k < (R > 1 ? M : 0); k++)
      for (let q = 1; q < R; q++) {
        const o = 2 * ((R - 1) * k + q - 1);
        this.wq[o] = Math.cos((2 * Math.PI * q * k) / m);
        this.wq[o + 1] = -Math.sin((2 * Math.PI * q * k) / m);
      }
  }

  /** The sub-FFTs of the radix's stride subsequences of (src[2j], src[2j + 1]) into s (or z for radix 1). */
  private subTransforms(src: Float64Array): void {
    const R = this.radix;
    if (R === 1) {
      this.sub.transform(src, 0, 2, this.z);
      return;
    }
    // Sub-FFT r takes element Rt + r, i.e. (src[2Rt + 2r], src[2Rt + 2r + 1]).
    const { subs } = this;
    for (let r = 0; r < R; r++) this.sub.transform(src, 2 * r, 2 * R, subs[r]);
  }

  /** g[o..o + 2R) = Z[k + sM], s < R: the radix-3 or radix-5 butterfly of column k. */
  private butterfly(k: number, o: number): void {
    const { s, wq, g } = this;
    const M2 = 2 * this.sub.size;
    const k2 = 2 * k;
    if (this.radix === 3) {
      const t = 4 * k;
      const xr = s[k2];
      const xi = s[k2 + 1];
      const b1r = s[M2 + k2];
      const b1i = s[M2 + k2 + 1];
      const c1r = s[2 * M2 + k2];
      const c1i = s[2 * M2 + k2 + 1];
      const br = b1r * wq[t] - b1i * wq[t + 1];
      const bi = b1r * wq[t + 1] + b1i * wq[t];
      const cr = c1r * wq[t + 2] - c1i * wq[t + 3];
      const ci = c1r * wq[t + 3] + c1i * wq[t + 2];
      const sr = br + cr;
      const si = bi + ci;
      const dr = SIN60 * (br - cr);
      const di = SIN60 * (bi - ci);
      const hr = xr - 0.5 * sr;
      const hi = xi - 0.5 * si;
      g[o] = xr + sr;
      g[o + 1] = xi + si;
      // -i sin60 d and +i sin60 d.
      g[o + 2] = hr + di;
      g[o + 3] = hi - dr;
      g[o + 4] = hr - di;
      g[o + 5] = hi + dr;
      return;
    }
    const t = 8 * k;
    const x0r = s[k2];
    const x0i = s[k2 + 1];
    let ar = s[M2 + k2];
    let ai = s[M2 + k2 + 1];
    const x1r = ar * wq[t] - ai * wq[t + 1];
    const x1i = ar * wq[t + 1] + ai * wq[t];
    ar = s[2 * M2 + k2];
    ai = s[2 * M2 + k2 + 1];
    const x2r = ar * wq[t + 2] - ai * wq[t + 3];
    const x2i = ar * wq[t + 3] + ai * wq[t + 2];
    ar = s[3 * M2 + k2];
    ai = s[3 * M2 + k2 + 1];
    const x3r = ar * wq[t + 4] - ai * wq[t + 5];
    const x3i = ar * wq[t + 5] + ai * wq[t + 4];
    ar = s[4 * M2 + k2];
    ai = s[4 * M2 + k2 + 1];
    const x4r = ar * wq[t + 6] - ai * wq[t + 7];
    const x4i = ar * wq[t + 7] + ai * wq[t + 6];
    // 5-point DFT: X1,4 = a1 -+ i b1, X2,3 = a2 -+ i b2.
    const t1r = x1r + x4r;
    const t1i = x1i + x4i;
    const t2r = x2r + x3r;
    const t2i = x2i + x3i;
    const t3r = x1r - x4r;
    const t3i = x1i - x4i;
    const t4r = x2r - x3r;
    const t4i = x2i - x3i;
    const a1r = x0r + C51 * t1r + C52 * t2r;
    const a1i = x0i + C51 * t1i + C52 * t2i;
    const a2r = x0r + C52 * t1r + C51 * t2r;
    const a2i = x0i + C52 * t1i + C51 * t2i;
    const b1r = S51 * t3r + S52 * t4r;
    const b1i = S51 * t3i + S52 * t4i;
    const b2r = S52 * t3r - S51 * t4r;
    const b2i = S52 * t3i - S51 * t4i;
    g[o] = x0r + t1r + t2r;
    g[o + 1] = x0i + t1i + t2i;
    g[o + 2] = a1r + b1i;
    g[o + 3] = a1i - b1r;
    g[o + 4] = a2r + b2i;
    g[o + 5] = a2i - b2r;
    g[o + 6] = a2r - b2i;
    g[o + 7] = a2i + b2r;
    g[o + 8] = a1r - b1i;
    g[o + 9] = a1i + b1r;
  }

  /** z = complex FFT of the m values (src[2j], src[2j + 1]). */
  private complexForward(src: Float64Array): void {
    this.subTransforms(src);
    const R = this.radix;
    if (R === 1) return;
    const { z, g } = this;
    const M = this.sub.size;
    for (let k = 0; k < M; k++) {
      this.butterfly(k, 0);
      for (let q = 0; q < R; q++) {
        z[2 * (k + q * M)] = g[2 * q];
        z[2 * (k + q * M) + 1] = g[2 * q + 1];
      }
    }
  }

  /** The input as a Float64Array of length n (zero-padded copy when shorter or of another type). */
  private padded(x: Float64Array | readonly number[]): Float64Array {
    if (x instanceof Float64Array && x.length === this.n) return x;
    const { pad } = this;
    const len = Math.min(x.length, this.n);
    for (let i = 0; i < len; i++) pad[i] = x[i];
    pad.fill(0, len);
    return pad;
  }

  /**
   * Spectrum X[k], k = 0..n/2, of the real sequence x (zero-padded to n when shorter).
   * outRe/outIm must have length >= n/2 + 1.
   */
  forward(x: Float64Array | readonly number[], outRe: Float64Array, outIm: Float64Array): void {
    this.run(this.padded(x), outRe, outIm, this.m, false);
  }

  /** forward() for X[0..kmax] only (the other values of outRe/outIm are left as they were). */
  forwardUpTo(
    x: Float64Array | readonly number[],
    outRe: Float64Array,
    outIm: Float64Array,
    kmax: number,
  ): void {
    this.run(this.padded(x), outRe, outIm, kmax, false);
  }

  /** Power spectrum |X[k]|^2, k = 0..n/2, of x (zero-padded to n when shorter). */
  power(x: Float64Array | readonly number[], out: Float64Array): void {
    this.run(this.padded(x), out, out, this.m, true);
  }

  /**
   * X[0..kmax] into (outRe, outIm), or |X|^2 into outRe when `power`. With E, O the spectra of the
   * even and odd samples, X[k] = E[k] + W^k O[k], E = (Z[k] + conj Z[m-k]) / 2,
   * O = (Z[k] - conj Z[m-k]) / 2i, and X[m-k] = conj(E[k] - W^k O[k]): each pair (k, m - k) comes
   * from Z[k] and Z[m-k] (see emit()).
   */
  private run(x: Float64Array, outRe: Float64Array, outIm: Float64Array, kmax: number, power: boolean): void {
    const { m, z, w } = this;
    const R = this.radix;
    this.subTransforms(x);
    if (R === 1) {
      for (let k = 0; k <= m >> 1; k++) {
        const j2 = k === 0 ? 0 : 2 * (m - k);
        emit(outRe, outIm, w, k, m, kmax, power, z[2 * k], z[2 * k + 1], z[j2], z[j2 + 1]);
      }
      return;
    }
    // The radix butterflies fused with the split: the butterflies of columns k and M - k give
    // Z[k + sM] and Z[M - k + sM] (s < R), and Z[k + sM] pairs with Z[m - k - sM] = Z[M - k + (R-1-s) M].
    const { g } = this;
    const M = this.sub.size;
    const o2 = 2 * R;
    const half = (R - 1) >> 1;
    this.butterfly(0, 0);
    emit(outRe, outIm, w, 0, m, kmax, power, g[0], g[1], g[0], g[1]);
    for (let q = 1; q <= half; q++)
      emit(
        outRe,
        outIm,
        w,
        q * M,
        m,
        kmax,
        power,
        g[2 * q],
        g[2 * q + 1],
        g[2 * (R - q)],
        g[2 * (R - q) + 1],
      );
    for (let k = 1; k <= M >> 1; k++) {
      this.butterfly(k, 0);
      this.butterfly(M - k, o2);
      for (let q = 0; q < R; q++) {
        const p = o2 + 2 * (R - 1 - q);
        if (q <= half)
          emit(outRe, outIm, w, k + q * M, m, kmax, power, g[2 * q], g[2 * q + 1], g[p], g[p + 1]);
        else
          emit(
            outRe,
            outIm,
            w,
            M - k + (R - 1 - q) * M,
            m,
            kmax,
            power,
            g[p],
            g[p + 1],
            g[2 * q],
            g[2 * q + 1],
          );
      }
    }
  }

  /** Real sequence (length n) whose spectrum is the Hermitian X[k], k = 0..n/2; inverse(forward(x)) = x. */
  inverse(re: Float64Array, im: Float64Array, out: Float64Array): void {
    const { m, z, pad: u } = this;
    // Z[k] = E[k] + i O[k] with E = (X[k] + conj X[m-k]) / 2, O = (X[k] - conj X[m-k]) / 2 * W^-k; then an
    // inverse FFT as a forward FFT of the conjugate.
    for (let k = 0; k < m; k++) {
      const a = re[k];
      const b = im[k];
      const c = re[m - k];
      const d = -im[m - k];
      const er = 0.5 * (a + c);
      const ei = 0.5 * (b + d);
      const dr = 0.5 * (a - c);
      const di = 0.5 * (b - d);
      const ang = (2 * Math.PI * k) / this.n;
      const w1 = Math.cos(ang);
      const w2 = -Math.sin(ang);
      const or = dr * w1 + di * w2;
      const oi = di * w1 - dr * w2;
      u[2 * k] = er - oi;
      u[2 * k + 1] = -(ei + or);
    }
    this.complexForward(u);
    const s = 1 / m;
    for (let j = 0; j < m; j++) {
      out[2 * j] = z[2 * j] * s;
      out[2 * j + 1] = -z[2 * j + 1] * s;
    }
  }
}

const cache = new Map<number, RealFft>();

/** A shared RealFft of size n (its tables are built once per size). */
export function realFft(n: number): RealFft {
  let f = cache.get(n);
  if (f === undefined) {
    f = new RealFft(n);
    cache.set(n, f);
  }
  return f;
}

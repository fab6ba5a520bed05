/**
 * FFT of real sequences of length n = 2^k or 3 * 2^k, computed as one complex FFT of half the length
 * (even samples as real part, odd samples as imaginary part) followed by the usual split into the
 * spectrum of the real sequence. The complex FFT is radix-4 (plus one radix-2 stage when needed) on
 * bit-reversed input; for 3 * 2^k, three such FFTs of the stride-3 subsequences are combined by one
 * radix-3 pass. Tables are precomputed once per size. Used for the autocorrelations of Praat's pitch
 * analysis (algorithms.md 6.1 steps 4-5), where 3 * 2^k sizes save a quarter of the work.
 */

/** Complex FFT of a power-of-2 size, in place on arrays holding bit-reversed input. */
class Pow2Fft {
  readonly size: number;
  readonly rev: Uint32Array;
  readonly oddStages: boolean;
  private readonly passTwiddles: Float64Array[];

  constructor(size: number) {
    this.size = size;
    let bits = 0;
    while (1 << bits < size) bits++;
    this.rev = new Uint32Array(size);
    for (let i = 0; i < size; i++) {
      let r = 0;
      for (let b = 0; b < bits; b++) if (i & (1 << b)) r |= 1 << (bits - 1 - b);
      this.rev[i] = r;
    }
    this.oddStages = bits % 2 === 1;
    // Per radix-4 pass of quarter-span q: [u, v, w] = [W^2j, W^j, W^3j] with W = e^{-2 pi i / 4q},
    // for j < q, interleaved.
    this.passTwiddles = [];
    for (let q = this.oddStages ? 2 : 1; 4 * q <= size; q *= 4) {
      const tw = new Float64Array(6 * q);
      for (let j = 0; j < q; j++) {
        const ang = (-2 * Math.PI * j) / (4 * q);
        tw[6 * j] = Math.cos(2 * ang);
        tw[6 * j + 1] = Math.sin(2 * ang);
        tw[6 * j + 2] = Math.cos(ang);
        tw[6 * j + 3] = Math.sin(ang);
        tw[6 * j + 4] = Math.cos(3 * ang);
        tw[6 * j + 5] = Math.sin(3 * ang);
      }
      this.passTwiddles.push(tw);
    }
  }

  /** Forward FFT in place; `firstStageDone` when the caller already did the radix-2 stage. */
  run(zr: Float64Array, zi: Float64Array, firstStageDone = false): void {
    const m = this.size;
    let q = 1;
    if (this.oddStages) {
      if (!firstStageDone) {
        for (let a = 0; a < m; a += 2) {
          const b = a + 1;
          const xr = zr[b];
          const xi = zi[b];
          zr[b] = zr[a] - xr;
          zi[b] = zi[a] - xi;
          zr[a] += xr;
          zi[a] += xi;
        }
      }
      q = 2;
    }
    for (let pass = 0; 4 * q <= m; q *= 4, pass++) {
      const size = 4 * q;
      const tw = this.passTwiddles[pass];
      // Blocks outer, twiddles inner: sequential access to the data and to this pass's twiddles.
      for (let start = 0; start < m; start += size) {
        for (let j = 0; j < q; j++) {
          const t = 6 * j;
          const ur = tw[t];
          const ui = tw[t + 1];
          const vr = tw[t + 2];
          const vi = tw[t + 3];
          const wr = tw[t + 4];
          const wi = tw[t + 5];
          const a = start + j;
          const a1 = a + q;
          const a2 = a1 + q;
          const a3 = a2 + q;
          const x0r = zr[a];
          const x0i = zi[a];
          const x1r = zr[a1];
          const x1i = zi[a1];
          const x2r = zr[a2];
          const x2i = zi[a2];
          const x3r = zr[a3];
          const x3i = zi[a3];
          // u = v^2 on x1, v on x2, w = v^3 on x3 (radix 4 with three multiplications).
          const t1r = x1r * ur - x1i * ui;
          const t1i = x1r * ui + x1i * ur;
          const t2r = x2r * vr - x2i * vi;
          const t2i = x2r * vi + x2i * vr;
          const t3r = x3r * wr - x3i * wi;
          const t3i = x3r * wi + x3i * wr;
          const ar = x0r + t1r;
          const ai = x0i + t1i;
          const br = x0r - t1r;
          const bi = x0i - t1i;
          const cr = t2r + t3r;
          const ci = t2i + t3i;
          const dr = t2r - t3r;
          const di = t2i - t3i;
          zr[a] = ar + cr;
          zi[a] = ai + ci;
          zr[a2] = ar - cr;
          zi[a2] = ai - ci;
          // b - i d and b + i d.
          zr[a1] = br + di;
          zi[a1] = bi - dr;
          zr[a3] = br - di;
          zi[a3] = bi + dr;
        }
      }
    }
  }
}

const SIN60 = Math.sqrt(3) / 2;

export class RealFft {
  readonly n: number;
  /** Complex size n / 2. */
  private readonly m: number;
  /** 1 for m = 2^k, 3 for m = 3 * 2^k. */
  private readonly radix: number;
  private readonly sub: Pow2Fft;
  /** e^{-2 pi i k / n} for k <= m (the real-to-complex split's twiddles). */
  private readonly wr: Float64Array;
  private readonly wi: Float64Array;
  /** The complex FFT's result (natural order). */
  private readonly zr: Float64Array;
  private readonly zi: Float64Array;
  /** For radix 3: the three sub-FFT buffers and the twiddles W_m^k, W_m^2k. */
  private readonly br: Float64Array[] = [];
  private readonly bi: Float64Array[] = [];
  private readonly t1r: Float64Array = new Float64Array(0);
  private readonly t1i: Float64Array = new Float64Array(0);
  private readonly t2r: Float64Array = new Float64Array(0);
  private readonly t2i: Float64Array = new Float64Array(0);
  private readonly ur: Float64Array;
  private readonly ui: Float64Array;

  constructor(n: number) {
    const p2 = (v: number) => v >= 1 && (v & (v - 1)) === 0;
    if (!Number.isInteger(n) || n < 4 || !(p2(n) || (n % 3 === 0 && p2(n / 3) && n >= 6)))
      throw new RangeError(`FFT size must be 2^k >= 4 or 3 * 2^k >= 6, got ${n}`);
    this.n = n;
    const m = n >> 1;
    this.m = m;
    this.radix = p2(m) ? 1 : 3;
    const M = m / this.radix;
    this.sub = new Pow2Fft(M);
    this.wr = new Float64Array(m + 1);
    this.wi = new Float64Array(m + 1);
    for (let k = 0; k <= m; k++) {
      this.wr[k] = Math.cos((2 * Math.PI * k) / n);
      this.wi[k] = -Math.sin((2 * Math.PI * k) / n);
    }
    this.zr = new Float64Array(m);
    this.zi = new Float64Array(m);
    this.ur = new Float64Array(m);
    this.ui = new Float64Array(m);
    if (this.radix === 3) {
      for (let r = 0; r < 3; r++) {
        this.br.push(new Float64Array(M));
        this.bi.push(new Float64Array(M));
      }
      this.t1r = new Float64Array(M);
      this.t1i = new Float64Array(M);
      this.t2r = new Float64Array(M);
      this.t2i = new Float64Array(M);
      for (let k = 0; k < M; k++) {
        this.t1r[k] = Math.cos((2 * Math.PI * k) / m);
        this.t1i[k] = -Math.sin((2 * Math.PI * k) / m);
        this.t2r[k] = Math.cos((4 * Math.PI * k) / m);
        this.t2i[k] = -Math.sin((4 * Math.PI * k) / m);
      }
    }
  }

  /** Complex FFT of (inR, inI) (length m, natural order; len values, the rest zero) into zr, zi. */
  private complexForward(inR: Float64Array, inI: Float64Array): void {
    const { m, zr, zi, sub } = this;
    const rev = sub.rev;
    if (this.radix === 1) {
      for (let j = 0; j < m; j++) {
        const r = rev[j];
        zr[r] = inR[j];
        zi[r] = inI[j];
      }
      sub.run(zr, zi);
      return;
    }
    const M = sub.size;
    for (let r = 0; r < 3; r++) {
      const br = this.br[r];
      const bi = this.bi[r];
      for (let t = 0; t < M; t++) {
        const p = rev[t];
        br[p] = inR[3 * t + r];
        bi[p] = inI[3 * t + r];
      }
      sub.run(br, bi);
    }
    this.combine3();
  }

  /** X[k + sM] = A[k] + w^s W^k B[k] + w^2s W^2k C[k] (w = e^{-2 pi i / 3}), s = 0, 1, 2. */
  private combine3(): void {
    const { zr, zi, t1r, t1i, t2r, t2i } = this;
    const M = this.sub.size;
    const [ar, b1r, c1r] = this.br;
    const [ai, b1i, c1i] = this.bi;
    for (let k = 0; k < M; k++) {
      const xr = ar[k];
      const xi = ai[k];
      const br = b1r[k] * t1r[k] - b1i[k] * t1i[k];
      const bi = b1r[k] * t1i[k] + b1i[k] * t1r[k];
      const cr = c1r[k] * t2r[k] - c1i[k] * t2i[k];
      const ci = c1r[k] * t2i[k] + c1i[k] * t2r[k];
      const sr = br + cr;
      const si = bi + ci;
      const dr = SIN60 * (br - cr);
      const di = SIN60 * (bi - ci);
      const hr = xr - 0.5 * sr;
      const hi = xi - 0.5 * si;
      zr[k] = xr + sr;
      zi[k] = xi + si;
      // -i sin60 d and +i sin60 d.
      zr[k + M] = hr + di;
      zi[k + M] = hi - dr;
      zr[k + 2 * M] = hr - di;
      zi[k + 2 * M] = hi + dr;
    }
  }

  /**
   * Spectrum X[k], k = 0..n/2, of the real sequence x (zero-padded to n when shorter).
   * outRe/outIm must have length >= n/2 + 1.
   */
  forward(x: Float64Array | readonly number[], outRe: Float64Array, outIm: Float64Array): void {
    const { m, zr, zi } = this;
    const len = Math.min(x.length, 2 * m);
    if (this.radix === 1 && this.sub.oddStages && len <= m) {
      // Only the first half of z is non-zero: its first radix-2 stage pairs z[j] (at rev[j], even)
      // with the zero z[j + m/2] (at rev[j] + 1), so both outputs equal z[j]; do it while loading.
      const rev = this.sub.rev;
      for (let j = 0; j < m >> 1; j++) {
        const r = rev[j];
        const e = 2 * j;
        const re = e < len ? x[e] : 0;
        const im = e + 1 < len ? x[e + 1] : 0;
        zr[r] = re;
        zi[r] = im;
        zr[r + 1] = re;
        zi[r + 1] = im;
      }
      this.sub.run(zr, zi, true);
    } else if (this.radix === 3) {
      // z[3t + r] = x[6t + 2r] + i x[6t + 2r + 1] goes straight to sub-FFT r, bit-reversed.
      const sub = this.sub;
      const rev = sub.rev;
      const M = sub.size;
      for (let r = 0; r < 3; r++) {
        const br = this.br[r];
        const bi = this.bi[r];
        for (let t = 0; t < M; t++) {
          const e = 6 * t + 2 * r;
          const p = rev[t];
          br[p] = e < len ? x[e] : 0;
          bi[p] = e + 1 < len ? x[e + 1] : 0;
        }
        sub.run(br, bi);
      }
      this.combine3();
    } else {
      const { ur, ui } = this;
      for (let j = 0; j < m; j++) {
        const e = 2 * j;
        ur[j] = e < len ? x[e] : 0;
        ui[j] = e + 1 < len ? x[e + 1] : 0;
      }
      this.complexForward(ur, ui);
    }
    const { wr, wi } = this;
    // X[k] = E[k] + W^k O[k], with E, O the spectra of the even and odd samples:
    // E = (Z[k] + conj Z[m-k]) / 2, O = (Z[k] - conj Z[m-k]) / 2i.
    outRe[0] = zr[0] + zi[0];
    outIm[0] = 0;
    outRe[m] = zr[0] - zi[0];
    outIm[m] = 0;
    for (let k = 1; k < m; k++) {
      const a = zr[k];
      const b = zi[k];
      const c = zr[m - k];
      const d = zi[m - k];
      const er = 0.5 * (a + c);
      const ei = 0.5 * (b - d);
      const or = 0.5 * (b + d);
      const oi = -0.5 * (a - c);
      const w1 = wr[k];
      const w2 = wi[k];
      outRe[k] = er + w1 * or - w2 * oi;
      outIm[k] = ei + w1 * oi + w2 * or;
    }
  }

  /** Real sequence (length n) whose spectrum is the Hermitian X[k], k = 0..n/2; inverse(forward(x)) = x. */
  inverse(re: Float64Array, im: Float64Array, out: Float64Array): void {
    const { m, zr, zi, wr, wi, ur, ui } = this;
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
      const or = dr * wr[k] + di * wi[k];
      const oi = di * wr[k] - dr * wi[k];
      ur[k] = er - oi;
      ui[k] = -(ei + or);
    }
    this.complexForward(ur, ui);
    const s = 1 / m;
    for (let j = 0; j < m; j++) {
      out[2 * j] = zr[j] * s;
      out[2 * j + 1] = -zi[j] * s;
    }
  }
}

/**
 * DCT-I of y[0..n] (n a power of 2 >= 4): Y_j = (y_0 + (-1)^j y_n) / 2 + sum_{k=1}^{n-1} y_k cos(pi j k / n),
 * j = 0..n, by one real FFT of length n (Numerical Recipes' cosft1 construction: fold y into
 * z_k = (y_k + y_{n-k}) / 2 - sin(pi k / n) (y_k - y_{n-k}); the even outputs are Re Z, the odd ones a
 * running sum of -Im Z). The inverse DFT of a real, even spectrum of length 2n is Y / n, so this gives
 * an autocorrelation from a power spectrum at half the cost of a full inverse.
 */
export class CosineTransform {
  readonly n: number;
  private readonly fft: RealFft;
  private readonly sn: Float64Array;
  private readonly cs: Float64Array;
  private readonly z: Float64Array;
  private readonly re: Float64Array;
  private readonly im: Float64Array;

  constructor(n: number) {
    this.fft = new RealFft(n);
    this.n = n;
    this.sn = new Float64Array(n / 2);
    this.cs = new Float64Array(n / 2);
    for (let k = 0; k < n / 2; k++) {
      this.sn[k] = Math.sin((Math.PI * k) / n);
      this.cs[k] = Math.cos((Math.PI * k) / n);
    }
    this.z = new Float64Array(n);
    this.re = new Float64Array(n / 2 + 1);
    this.im = new Float64Array(n / 2 + 1);
  }

  /** y has n + 1 values; out receives Y_0..Y_limit (limit <= n). */
  transform(y: Float64Array, out: Float64Array, limit = this.n): void {
    const { n, z, sn, cs, re, im } = this;
    const h = n >> 1;
    z[0] = 0.5 * (y[0] + y[n]);
    let sum = 0.5 * (y[0] - y[n]);
    for (let k = 1; k < h; k++) {
      const a = y[k];
      const b = y[n - k];
      const mean = 0.5 * (a + b);
      const diff = a - b;
      z[k] = mean - sn[k] * diff;
      z[n - k] = mean + sn[k] * diff;
      sum += cs[k] * diff;
    }
    z[h] = y[h];
    this.fft.forward(z, re, im);
    // Y_{2m} = Re Z_m; Y_1 = sum; Y_{2m+1} = Y_{2m-1} - Im Z_m.
    for (let j = 0; j <= limit; j++) {
      if ((j & 1) === 0) out[j] = re[j >> 1];
      else {
        if (j > 1) sum -= im[(j - 1) >> 1];
        out[j] = sum;
      }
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

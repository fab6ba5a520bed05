/**
 * Radix-2 FFT of real sequences, computed as one complex FFT of half the length (the even samples as
 * real part, the odd samples as imaginary part), with bit-reversal and twiddle tables precomputed
 * once per size. Used for the autocorrelations of Praat's pitch analysis (algorithms.md 6.1 step 4-5).
 */
export class RealFft {
  readonly n: number;
  private readonly m: number;
  private readonly rev: Uint32Array;
  /** e^{-2 pi i k / m} for k < m/2 (the complex FFT's twiddles). */
  private readonly cr: Float64Array;
  private readonly ci: Float64Array;
  /** e^{-2 pi i k / n} for k <= m (the real-to-complex split's twiddles). */
  private readonly wr: Float64Array;
  private readonly wi: Float64Array;
  private readonly zr: Float64Array;
  private readonly zi: Float64Array;
  private readonly oddStages: boolean;
  private readonly passTwiddles: Float64Array[];

  constructor(n: number) {
    if (!Number.isInteger(n) || n < 4 || (n & (n - 1)) !== 0)
      throw new RangeError(`FFT size must be a power of 2 >= 4, got ${n}`);
    this.n = n;
    const m = n >> 1;
    this.m = m;
    let bits = 0;
    while (1 << bits < m) bits++;
    this.rev = new Uint32Array(m);
    for (let i = 0; i < m; i++) {
      let r = 0;
      for (let b = 0; b < bits; b++) if (i & (1 << b)) r |= 1 << (bits - 1 - b);
      this.rev[i] = r;
    }
    this.cr = new Float64Array(Math.max(1, m >> 1));
    this.ci = new Float64Array(Math.max(1, m >> 1));
    for (let k = 0; k < m >> 1; k++) {
      this.cr[k] = Math.cos((2 * Math.PI * k) / m);
      this.ci[k] = -Math.sin((2 * Math.PI * k) / m);
    }
    this.wr = new Float64Array(m + 1);
    this.wi = new Float64Array(m + 1);
    for (let k = 0; k <= m; k++) {
      this.wr[k] = Math.cos((2 * Math.PI * k) / n);
      this.wi[k] = -Math.sin((2 * Math.PI * k) / n);
    }
    this.zr = new Float64Array(m);
    this.zi = new Float64Array(m);
    let stages = 0;
    while (1 << stages < m) stages++;
    this.oddStages = stages % 2 === 1;
    // Per radix-4 pass of quarter-span q: [u, v, w] = [W^2j, W^j, W^3j] with W = e^{-2 pi i / 4q},
    // for j < q, interleaved.
    this.passTwiddles = [];
    for (let q = this.oddStages ? 2 : 1; 4 * q <= m; q *= 4) {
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

  /**
   * In-place forward complex FFT of (zr, zi), length m, input already in bit-reversed order.
   * Decimation in time on bit-reversed input; pairs of radix-2 stages are done as one radix-4 pass
   * (three twiddle multiplications per four points), after one radix-2 stage when log2(m) is odd.
   */
  private complexForward(firstStageDone: boolean): void {
    const { m, zr, zi } = this;
    let q = 1;
    if (this.oddStages && firstStageDone) q = 2;
    else if (this.oddStages) {
      // One plain radix-2 stage of size 2 (twiddle 1).
      for (let a = 0; a < m; a += 2) {
        const b = a + 1;
        const xr = zr[b];
        const xi = zi[b];
        zr[b] = zr[a] - xr;
        zi[b] = zi[a] - xi;
        zr[a] += xr;
        zi[a] += xi;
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

  /**
   * Spectrum X[k], k = 0..n/2, of the real sequence x (zero-padded to n when shorter).
   * outRe/outIm must have length >= n/2 + 1.
   */
  forward(x: Float64Array | readonly number[], outRe: Float64Array, outIm: Float64Array): void {
    const { m, zr, zi, rev } = this;
    const len = Math.min(x.length, 2 * m);
    if (this.oddStages && len <= m) {
      // Only the first half of z is non-zero: its first radix-2 stage pairs z[j] (at rev[j], even)
      // with the zero z[j + m/2] (at rev[j] + 1), so both outputs equal z[j]; do it while loading.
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
      this.complexForward(true);
    } else {
      const pairs = len >> 1;
      for (let j = 0; j < pairs; j++) {
        const r = rev[j];
        zr[r] = x[2 * j];
        zi[r] = x[2 * j + 1];
      }
      let j = pairs;
      if (len & 1) {
        zr[rev[j]] = x[len - 1];
        zi[rev[j]] = 0;
        j++;
      }
      for (; j < m; j++) {
        const r = rev[j];
        zr[r] = 0;
        zi[r] = 0;
      }
      this.complexForward(false);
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
    const { m, zr, zi, rev, wr, wi } = this;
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
      // multiply (dr + i di) by conj(W^k) = wr - i wi
      const or = dr * wr[k] + di * wi[k];
      const oi = di * wr[k] - dr * wi[k];
      const r = rev[k];
      zr[r] = er - oi;
      zi[r] = -(ei + or);
    }
    this.complexForward(false);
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

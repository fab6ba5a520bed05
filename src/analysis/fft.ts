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
  }

  /**
   * In-place forward complex FFT of (zr, zi), length m, input already in bit-reversed order.
   * Decimation in time; pairs of radix-2 stages are fused (radix 2^2), so each pass over the data
   * does two stages in registers.
   */
  private complexForward(): void {
    const { m, zr, zi, cr, ci } = this;
    let q = 1;
    let stages = 0;
    while (1 << stages < m) stages++;
    if (stages % 2 === 1) {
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
    for (; 4 * q <= m; q *= 4) {
      const size = 4 * q;
      const su = (m / (2 * q)) | 0;
      const sv = (m / size) | 0;
      for (let j = 0; j < q; j++) {
        const ur = cr[j * su];
        const ui = ci[j * su];
        const vr = cr[j * sv];
        const vi = ci[j * sv];
        for (let a = j; a < m; a += size) {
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
          // First stage: (x0, x1) and (x2, x3) with twiddle u.
          const t1r = x1r * ur - x1i * ui;
          const t1i = x1r * ui + x1i * ur;
          const t3r = x3r * ur - x3i * ui;
          const t3i = x3r * ui + x3i * ur;
          const y0r = x0r + t1r;
          const y0i = x0i + t1i;
          const y1r = x0r - t1r;
          const y1i = x0i - t1i;
          const y2r = x2r + t3r;
          const y2i = x2i + t3i;
          const y3r = x2r - t3r;
          const y3i = x2i - t3i;
          // Second stage: (y0, y2) with twiddle v, (y1, y3) with v * (-i).
          const s2r = y2r * vr - y2i * vi;
          const s2i = y2r * vi + y2i * vr;
          const s3r = y3r * vi + y3i * vr;
          const s3i = y3i * vi - y3r * vr;
          zr[a] = y0r + s2r;
          zi[a] = y0i + s2i;
          zr[a2] = y0r - s2r;
          zi[a2] = y0i - s2i;
          zr[a1] = y1r + s3r;
          zi[a1] = y1i + s3i;
          zr[a3] = y1r - s3r;
          zi[a3] = y1i - s3i;
        }
      }
    }
  }

  /**
   * Spectrum X[k], k = 0..n/2, of the real sequence x (zero-padded to n when shorter).
   * outRe/outIm must have length >= n/2 + 1.
   */
  forward(x: ArrayLike<number>, outRe: Float64Array, outIm: Float64Array): void {
    const { m, zr, zi, rev, wr, wi } = this;
    const len = x.length;
    for (let j = 0; j < m; j++) {
      const r = rev[j];
      const e = 2 * j;
      zr[r] = e < len ? x[e] : 0;
      zi[r] = e + 1 < len ? x[e + 1] : 0;
    }
    this.complexForward();
    for (let k = 0; k <= m; k++) {
      const a = zr[k === m ? 0 : k];
      const b = zi[k === m ? 0 : k];
      const mk = k === 0 ? 0 : m - k;
      const c = zr[mk];
      const d = zi[mk];
      const er = 0.5 * (a + c);
      const ei = 0.5 * (b - d);
      const or = 0.5 * (b + d);
      const oi = -0.5 * (a - c);
      outRe[k] = er + wr[k] * or - wi[k] * oi;
      outIm[k] = ei + wr[k] * oi + wi[k] * or;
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
    this.complexForward();
    const s = 1 / m;
    for (let j = 0; j < m; j++) {
      out[2 * j] = zr[j] * s;
      out[2 * j + 1] = -zi[j] * s;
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

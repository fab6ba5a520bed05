/**
 * Complex FFT of a power-of-2 size on interleaved [re, im] arrays, the core of the real FFT
 * (fft.ts): decimation in time, radix 4, whose first pass (radix 8 when the exponent is odd, else
 * radix 4, no twiddles) reads the input straight from its bit-reversed places, so no separate
 * permutation pass is needed. Tables (bit reversal, per-pass twiddles) are built once per size.
 */

/** Complex FFT of a power-of-2 size on interleaved data. */
export class Pow2Fft {
  readonly size: number;
  private readonly rev: Uint32Array;
  /** Size of the twiddle-free first pass: 1, 2, 4 or 8. */
  private readonly first: number;
  /** Per radix-4 pass of quarter-span q: [u, v, w] = [W^2j, W^j, W^3j], W = e^{-2 pi i / 4q}, j < q. */
  private readonly twiddles: Float64Array[] = [];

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
    this.first = bits === 0 ? 1 : bits === 1 ? 2 : bits % 2 === 0 ? 4 : 8;
    for (let q = this.first; 4 * q <= size; q *= 4) {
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
      this.twiddles.push(tw);
    }
  }

  /**
   * z (interleaved, natural order, 2 size values) = FFT of the complex sequence whose element j is
   * (src[off + stride j], src[off + stride j + 1]).
   */
  transform(src: Float64Array, off: number, stride: number, z: Float64Array): void {
    const { size: m, rev } = this;
    const f = this.first;
    if (f === 8) first8(src, off, stride, rev, m, z);
    else if (f === 4) first4(src, off, stride, rev, m, z);
    else if (f === 2) {
      const a = off;
      const b = off + stride;
      z[0] = src[a] + src[b];
      z[1] = src[a + 1] + src[b + 1];
      z[2] = src[a] - src[b];
      z[3] = src[a + 1] - src[b + 1];
    } else {
      z[0] = src[off];
      z[1] = src[off + 1];
    }
    let pass = 0;
    for (let q = f; 4 * q <= m; q *= 4) radix4Pass(z, m, q, this.twiddles[pass++]);
  }
}

/** First pass, radix 4 without twiddles: block b of 4 outputs from the inputs rev[b..b+3]. */
function first4(
  src: Float64Array,
  off: number,
  stride: number,
  rev: Uint32Array,
  m: number,
  z: Float64Array,
) {
  for (let b = 0; b < m; b += 4) {
    const i0 = off + stride * rev[b];
    const i1 = off + stride * rev[b + 1];
    const i2 = off + stride * rev[b + 2];
    const i3 = off + stride * rev[b + 3];
    const x0r = src[i0];
    const x0i = src[i0 + 1];
    const x1r = src[i1];
    const x1i = src[i1 + 1];
    const x2r = src[i2];
    const x2i = src[i2 + 1];
    const x3r = src[i3];
    const x3i = src[i3 + 1];
    const ar = x0r + x1r;
    const ai = x0i + x1i;
    const br = x0r - x1r;
    const bi = x0i - x1i;
    const cr = x2r + x3r;
    const ci = x2i + x3i;
    const dr = x2r - x3r;
    const di = x2i - x3i;
    const o = 2 * b;
    z[o] = ar + cr;
    z[o + 1] = ai + ci;
    z[o + 4] = ar - cr;
    z[o + 5] = ai - ci;
    // b - i d and b + i d.
    z[o + 2] = br + di;
    z[o + 3] = bi - dr;
    z[o + 6] = br - di;
    z[o + 7] = bi + dr;
  }
}

/** First pass, radix 8 without general twiddles (only e^{-i pi k / 4}): block b of 8 outputs. */
function first8(
  src: Float64Array,
  off: number,
  stride: number,
  rev: Uint32Array,
  m: number,
  z: Float64Array,
) {
  const H = Math.SQRT1_2;
  for (let b = 0; b < m; b += 8) {
    const i0 = off + stride * rev[b];
    const i1 = off + stride * rev[b + 1];
    const i2 = off + stride * rev[b + 2];
    const i3 = off + stride * rev[b + 3];
    const i4 = off + stride * rev[b + 4];
    const i5 = off + stride * rev[b + 5];
    const i6 = off + stride * rev[b + 6];
    const i7 = off + stride * rev[b + 7];
    // 2-point DFTs.
    const p0r = src[i0];
    const p0i = src[i0 + 1];
    const p1r = src[i1];
    const p1i = src[i1 + 1];
    const p2r = src[i2];
    const p2i = src[i2 + 1];
    const p3r = src[i3];
    const p3i = src[i3 + 1];
    const p4r = src[i4];
    const p4i = src[i4 + 1];
    const p5r = src[i5];
    const p5i = src[i5 + 1];
    const p6r = src[i6];
    const p6i = src[i6 + 1];
    const p7r = src[i7];
    const p7i = src[i7 + 1];
    const a0r = p0r + p1r;
    const a0i = p0i + p1i;
    const a1r = p0r - p1r;
    const a1i = p0i - p1i;
    const a2r = p2r + p3r;
    const a2i = p2i + p3i;
    const a3r = p2r - p3r;
    const a3i = p2i - p3i;
    const a4r = p4r + p5r;
    const a4i = p4i + p5i;
    const a5r = p4r - p5r;
    const a5i = p4i - p5i;
    const a6r = p6r + p7r;
    const a6i = p6i + p7i;
    const a7r = p6r - p7r;
    const a7i = p6i - p7i;
    // 4-point DFTs (twiddle -i on the odd halves).
    const b0r = a0r + a2r;
    const b0i = a0i + a2i;
    const b2r = a0r - a2r;
    const b2i = a0i - a2i;
    const b1r = a1r + a3i;
    const b1i = a1i - a3r;
    const b3r = a1r - a3i;
    const b3i = a1i + a3r;
    const b4r = a4r + a6r;
    const b4i = a4i + a6i;
    const b6r = a4r - a6r;
    const b6i = a4i - a6i;
    const b5r = a5r + a7i;
    const b5i = a5i - a7r;
    const b7r = a5r - a7i;
    const b7i = a5i + a7r;
    // 8-point DFT: b4..b7 times e^{-i pi k / 4}, k = 0..3.
    const t5r = H * (b5r + b5i);
    const t5i = H * (b5i - b5r);
    const t7r = H * (b7i - b7r);
    const t7i = -H * (b7r + b7i);
    const o = 2 * b;
    z[o] = b0r + b4r;
    z[o + 1] = b0i + b4i;
    z[o + 8] = b0r - b4r;
    z[o + 9] = b0i - b4i;
    z[o + 2] = b1r + t5r;
    z[o + 3] = b1i + t5i;
    z[o + 10] = b1r - t5r;
    z[o + 11] = b1i - t5i;
    z[o + 4] = b2r + b6i;
    z[o + 5] = b2i - b6r;
    z[o + 12] = b2r - b6i;
    z[o + 13] = b2i + b6r;
    z[o + 6] = b3r + t7r;
    z[o + 7] = b3i + t7i;
    z[o + 14] = b3r - t7r;
    z[o + 15] = b3i - t7i;
  }
}

/** One radix-4 DIT pass joining 4 DFTs of size q into one of size 4q, in place (interleaved, m complex). */
function radix4Pass(z: Float64Array, m: number, q: number, tw: Float64Array): void {
  const q2 = 2 * q;
  const span = 8 * q;
  const end = 2 * m;
  // Twiddles outer, blocks inner: each twiddle triple is loaded once per pass.
  for (let j = 0; j < q; j++) {
    const t = 6 * j;
    const ur = tw[t];
    const ui = tw[t + 1];
    const vr = tw[t + 2];
    const vi = tw[t + 3];
    const wr = tw[t + 4];
    const wi = tw[t + 5];
    for (let a = 2 * j; a < end; a += span) {
      const a1 = a + q2;
      const a2 = a1 + q2;
      const a3 = a2 + q2;
      const x0r = z[a];
      const x0i = z[a + 1];
      const x1r = z[a1];
      const x1i = z[a1 + 1];
      const x2r = z[a2];
      const x2i = z[a2 + 1];
      const x3r = z[a3];
      const x3i = z[a3 + 1];
      // The bit-reversed sub-DFT at offset q holds the inputs = 2 mod 4: it takes W^2j.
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
      z[a] = ar + cr;
      z[a + 1] = ai + ci;
      z[a2] = ar - cr;
      z[a2 + 1] = ai - ci;
      // b - i d and b + i d.
      z[a1] = br + di;
      z[a1 + 1] = bi - dr;
      z[a3] = br - di;
      z[a3 + 1] = bi + dr;
    }
  }
}

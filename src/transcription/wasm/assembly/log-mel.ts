/**
 * AssemblyScript source of the log-mel front end's WebAssembly kernel (built by
 * `npm run build:wasm` into ../log-mel-wasm.ts): the band
 * powers of frames, two frames at a time, one in each lane of a 128-bit SIMD pair (f64x2). Each step is
 * a line-for-line port of the JS path: the Hann window of log-mel.ts, the complex FFT of
 * src/analysis/pow2-fft.ts (first pass radix 4 or 8 from bit-reversed places, then radix-4 passes),
 * the real-to-complex split of src/analysis/fft.ts (emit, power mode) and the sparse filterbank sums.
 * Lane-wise f64 operations in the same order, never fused or reordered, so each lane gives the JS
 * path's doubles bit for bit; the pairs halve the instruction count and linear memory has no bounds or
 * type checks. Addresses are byte offsets set by the host (../log-mel-kernel.ts).
 *
 * Layout: a complex pair array holds element c as its real parts (lane 0: frame A, lane 1: frame B) at
 * 32 c and its imaginary parts at 32 c + 16. The windowed frame pair (sample i at 16 i) read as complex
 * elements (sample 2j + i sample 2j + 1) is such an array already.
 */

let m: i32 = 0; // complex FFT size (nFft / 2)
let first: i32 = 0; // 4 or 8: the twiddle-free first pass
let winLen: i32 = 0;
let nMel: i32 = 0;
let kmax: i32 = 0; // the highest bin any band reads: the split stops there
let winAt: usize = 0; // f64 x winLen
let revAt: usize = 0; // u32 x m
let twAt: usize = 0; // f64: per radix-4 pass of quarter span q, 6 q values [u, v, w] per j
let splitAt: usize = 0; // f64 x 2 (m / 2 + 1): e^{-2 pi i k / nFft} interleaved
let firstAt: usize = 0; // i32 x nMel: first bin of each band
let offAt: usize = 0; // i32 x (nMel + 1): band b's weights are [off[b], off[b + 1])
let weightAt: usize = 0; // f64
let frameAt: usize = 0; // v128 x 2m: the windowed frame pair (tail beyond winLen stays 0)
let zAt: usize = 0; // v128 x 2m: the FFT
let powerAt: usize = 0; // v128 x (m + 1)

export function setPlan(
  size: i32,
  firstPass: i32,
  windowLength: i32,
  bands: i32,
  win: usize,
  rev: usize,
  tw: usize,
  split: usize,
  firstBins: usize,
  off: usize,
  weights: usize,
  work: usize,
): void {
  m = size;
  first = firstPass;
  kmax = m;
  winLen = windowLength;
  nMel = bands;
  winAt = win;
  revAt = rev;
  twAt = tw;
  splitAt = split;
  firstAt = firstBins;
  offAt = off;
  weightAt = weights;
  frameAt = work;
  zAt = work + (<usize>m << 5);
  powerAt = zAt + (<usize>m << 5);
  memory.fill(frameAt, 0, <usize>m << 5);
  let hi = 0;
  for (let b = 0; b < nMel; b++) {
    const len = load<i32>(offAt + (<usize>(b + 1) << 2)) - load<i32>(offAt + (<usize>b << 2));
    const last = load<i32>(firstAt + (<usize>b << 2)) + len - 1;
    if (last > hi) hi = last;
  }
  kmax = hi;
}

@inline function re(base: usize, c: i32): v128 {
  return v128.load(base + (<usize>c << 5));
}
@inline function im(base: usize, c: i32): v128 {
  return v128.load(base + (<usize>c << 5), 16);
}
@inline function put(base: usize, c: i32, r: v128, i: v128): void {
  v128.store(base + (<usize>c << 5), r);
  v128.store(base + (<usize>c << 5), i, 16);
}
@inline function rev(b: i32): i32 {
  return load<i32>(revAt + (<usize>b << 2));
}

/** pow2-fft.ts first4: block b of 4 outputs from the inputs rev[b..b+3]. */
function first4(): void {
  for (let b = 0; b < m; b += 4) {
    const i0 = rev(b);
    const i1 = rev(b + 1);
    const i2 = rev(b + 2);
    const i3 = rev(b + 3);
    const x0r = re(frameAt, i0);
    const x0i = im(frameAt, i0);
    const x1r = re(frameAt, i1);
    const x1i = im(frameAt, i1);
    const x2r = re(frameAt, i2);
    const x2i = im(frameAt, i2);
    const x3r = re(frameAt, i3);
    const x3i = im(frameAt, i3);
    const ar = f64x2.add(x0r, x1r);
    const ai = f64x2.add(x0i, x1i);
    const br = f64x2.sub(x0r, x1r);
    const bi = f64x2.sub(x0i, x1i);
    const cr = f64x2.add(x2r, x3r);
    const ci = f64x2.add(x2i, x3i);
    const dr = f64x2.sub(x2r, x3r);
    const di = f64x2.sub(x2i, x3i);
    put(zAt, b, f64x2.add(ar, cr), f64x2.add(ai, ci));
    put(zAt, b + 2, f64x2.sub(ar, cr), f64x2.sub(ai, ci));
    put(zAt, b + 1, f64x2.add(br, di), f64x2.sub(bi, dr));
    put(zAt, b + 3, f64x2.sub(br, di), f64x2.add(bi, dr));
  }
}

/** pow2-fft.ts first8: block b of 8 outputs (twiddles e^{-i pi k / 4} only). */
function first8(): void {
  const H = f64x2.splat(Math.SQRT1_2);
  const mH = f64x2.splat(-Math.SQRT1_2);
  for (let b = 0; b < m; b += 8) {
    const i0 = rev(b);
    const i1 = rev(b + 1);
    const i2 = rev(b + 2);
    const i3 = rev(b + 3);
    const i4 = rev(b + 4);
    const i5 = rev(b + 5);
    const i6 = rev(b + 6);
    const i7 = rev(b + 7);
    const p0r = re(frameAt, i0);
    const p0i = im(frameAt, i0);
    const p1r = re(frameAt, i1);
    const p1i = im(frameAt, i1);
    const p2r = re(frameAt, i2);
    const p2i = im(frameAt, i2);
    const p3r = re(frameAt, i3);
    const p3i = im(frameAt, i3);
    const p4r = re(frameAt, i4);
    const p4i = im(frameAt, i4);
    const p5r = re(frameAt, i5);
    const p5i = im(frameAt, i5);
    const p6r = re(frameAt, i6);
    const p6i = im(frameAt, i6);
    const p7r = re(frameAt, i7);
    const p7i = im(frameAt, i7);
    const a0r = f64x2.add(p0r, p1r);
    const a0i = f64x2.add(p0i, p1i);
    const a1r = f64x2.sub(p0r, p1r);
    const a1i = f64x2.sub(p0i, p1i);
    const a2r = f64x2.add(p2r, p3r);
    const a2i = f64x2.add(p2i, p3i);
    const a3r = f64x2.sub(p2r, p3r);
    const a3i = f64x2.sub(p2i, p3i);
    const a4r = f64x2.add(p4r, p5r);
    const a4i = f64x2.add(p4i, p5i);
    const a5r = f64x2.sub(p4r, p5r);
    const a5i = f64x2.sub(p4i, p5i);
    const a6r = f64x2.add(p6r, p7r);
    const a6i = f64x2.add(p6i, p7i);
    const a7r = f64x2.sub(p6r, p7r);
    const a7i = f64x2.sub(p6i, p7i);
    const b0r = f64x2.add(a0r, a2r);
    const b0i = f64x2.add(a0i, a2i);
    const b2r = f64x2.sub(a0r, a2r);
    const b2i = f64x2.sub(a0i, a2i);
    const b1r = f64x2.add(a1r, a3i);
    const b1i = f64x2.sub(a1i, a3r);
    const b3r = f64x2.sub(a1r, a3i);
    const b3i = f64x2.add(a1i, a3r);
    const b4r = f64x2.add(a4r, a6r);
    const b4i = f64x2.add(a4i, a6i);
    const b6r = f64x2.sub(a4r, a6r);
    const b6i = f64x2.sub(a4i, a6i);
    const b5r = f64x2.add(a5r, a7i);
    const b5i = f64x2.sub(a5i, a7r);
    const b7r = f64x2.sub(a5r, a7i);
    const b7i = f64x2.add(a5i, a7r);
    const t5r = f64x2.mul(H, f64x2.add(b5r, b5i));
    const t5i = f64x2.mul(H, f64x2.sub(b5i, b5r));
    const t7r = f64x2.mul(H, f64x2.sub(b7i, b7r));
    const t7i = f64x2.mul(mH, f64x2.add(b7r, b7i));
    put(zAt, b, f64x2.add(b0r, b4r), f64x2.add(b0i, b4i));
    put(zAt, b + 4, f64x2.sub(b0r, b4r), f64x2.sub(b0i, b4i));
    put(zAt, b + 1, f64x2.add(b1r, t5r), f64x2.add(b1i, t5i));
    put(zAt, b + 5, f64x2.sub(b1r, t5r), f64x2.sub(b1i, t5i));
    put(zAt, b + 2, f64x2.add(b2r, b6i), f64x2.sub(b2i, b6r));
    put(zAt, b + 6, f64x2.sub(b2r, b6i), f64x2.add(b2i, b6r));
    put(zAt, b + 3, f64x2.add(b3r, t7r), f64x2.add(b3i, t7i));
    put(zAt, b + 7, f64x2.sub(b3r, t7r), f64x2.sub(b3i, t7i));
  }
}

/** pow2-fft.ts radix4Pass: 4 DFTs of size q into one of size 4q, in place. */
function radix4Pass(q: i32, tw: usize): void {
  const span = 4 * q;
  for (let j = 0; j < q; j++) {
    const t = tw + (<usize>j * 48);
    const ur = f64x2.splat(load<f64>(t));
    const ui = f64x2.splat(load<f64>(t, 8));
    const vr = f64x2.splat(load<f64>(t, 16));
    const vi = f64x2.splat(load<f64>(t, 24));
    const wr = f64x2.splat(load<f64>(t, 32));
    const wi = f64x2.splat(load<f64>(t, 40));
    for (let c = j; c < m; c += span) {
      const c1 = c + q;
      const c2 = c1 + q;
      const c3 = c2 + q;
      const x0r = re(zAt, c);
      const x0i = im(zAt, c);
      const x1r = re(zAt, c1);
      const x1i = im(zAt, c1);
      const x2r = re(zAt, c2);
      const x2i = im(zAt, c2);
      const x3r = re(zAt, c3);
      const x3i = im(zAt, c3);
      const t1r = f64x2.sub(f64x2.mul(x1r, ur), f64x2.mul(x1i, ui));
      const t1i = f64x2.add(f64x2.mul(x1r, ui), f64x2.mul(x1i, ur));
      const t2r = f64x2.sub(f64x2.mul(x2r, vr), f64x2.mul(x2i, vi));
      const t2i = f64x2.add(f64x2.mul(x2r, vi), f64x2.mul(x2i, vr));
      const t3r = f64x2.sub(f64x2.mul(x3r, wr), f64x2.mul(x3i, wi));
      const t3i = f64x2.add(f64x2.mul(x3r, wi), f64x2.mul(x3i, wr));
      const ar = f64x2.add(x0r, t1r);
      const ai = f64x2.add(x0i, t1i);
      const br = f64x2.sub(x0r, t1r);
      const bi = f64x2.sub(x0i, t1i);
      const cr = f64x2.add(t2r, t3r);
      const ci = f64x2.add(t2i, t3i);
      const dr = f64x2.sub(t2r, t3r);
      const di = f64x2.sub(t2i, t3i);
      put(zAt, c, f64x2.add(ar, cr), f64x2.add(ai, ci));
      put(zAt, c2, f64x2.sub(ar, cr), f64x2.sub(ai, ci));
      put(zAt, c1, f64x2.add(br, di), f64x2.sub(bi, dr));
      put(zAt, c3, f64x2.sub(br, di), f64x2.add(bi, dr));
    }
  }
}

@inline function sq(r: v128, i: v128): v128 {
  return f64x2.add(f64x2.mul(r, r), f64x2.mul(i, i));
}

/**
 * fft.ts run (radix 1) + emit in power mode: |X[k]|^2 into the power pairs, for the pairs (k, m - k)
 * with k <= kmax (m - k >= m / 2 is above kmax unless kmax reaches m / 2: the bands read no other bin).
 */
function split(): void {
  const half = f64x2.splat(0.5);
  const mhalf = f64x2.splat(-0.5);
  const zero = f64x2.splat(0);
  const end = kmax < m >> 1 ? kmax : m >> 1;
  for (let k = 0; k <= end; k++) {
    const j2 = k == 0 ? 0 : m - k;
    const a = re(zAt, k);
    const b = im(zAt, k);
    const c = re(zAt, j2);
    const d = im(zAt, j2);
    let r1: v128;
    let i1: v128;
    let r2: v128;
    let i2: v128;
    if (k == 0) {
      r1 = f64x2.add(a, b);
      i1 = zero;
      r2 = f64x2.sub(a, b);
      i2 = zero;
    } else {
      const er = f64x2.mul(half, f64x2.add(a, c));
      const ei = f64x2.mul(half, f64x2.sub(b, d));
      const or = f64x2.mul(half, f64x2.add(b, d));
      const oi = f64x2.mul(mhalf, f64x2.sub(a, c));
      const w1 = f64x2.splat(load<f64>(splitAt + (<usize>k << 4)));
      const w2 = f64x2.splat(load<f64>(splitAt + (<usize>k << 4), 8));
      const pr = f64x2.sub(f64x2.mul(w1, or), f64x2.mul(w2, oi));
      const pi = f64x2.add(f64x2.mul(w1, oi), f64x2.mul(w2, or));
      r1 = f64x2.add(er, pr);
      i1 = f64x2.add(ei, pi);
      r2 = f64x2.sub(er, pr);
      i2 = f64x2.sub(pi, ei);
    }
    v128.store(powerAt + (<usize>k << 4), sq(r1, i1));
    v128.store(powerAt + (<usize>(m - k) << 4), sq(r2, i2));
  }
}

/**
 * Band powers sum_i w_i |X[first + i]|^2 of nFrames frames into out (f64, frame-major, nMel each).
 * Frame k's window starts at sample starts[k] of the span (f64 samples, zero-padded by the host).
 */
export function bandPowers(span: usize, starts: usize, nFrames: i32, out: usize): void {
  for (let k = 0; k < nFrames; k += 2) {
    const kb = k + 1 < nFrames ? k + 1 : k;
    const sa = span + (<usize>load<i32>(starts + (<usize>k << 2)) << 3);
    const sb = span + (<usize>load<i32>(starts + (<usize>kb << 2)) << 3);
    for (let i = 0; i < winLen; i++) {
      const o = <usize>i << 3;
      const x = f64x2.replace_lane(f64x2.splat(load<f64>(sa + o)), 1, load<f64>(sb + o));
      v128.store(frameAt + (<usize>i << 4), f64x2.mul(x, f64x2.splat(load<f64>(winAt + o))));
    }
    if (first == 8) first8();
    else first4();
    let tw = twAt;
    for (let q = first; 4 * q <= m; q *= 4) {
      radix4Pass(q, tw);
      tw += <usize>(48 * q);
    }
    split();
    const oa = out + (<usize>(k * nMel) << 3);
    const ob = out + (<usize>(kb * nMel) << 3);
    for (let b = 0; b < nMel; b++) {
      const lo = load<i32>(offAt + (<usize>b << 2));
      const hi = load<i32>(offAt + (<usize>(b + 1) << 2));
      const f = load<i32>(firstAt + (<usize>b << 2)) - lo;
      let p = f64x2.splat(0);
      for (let i = lo; i < hi; i++)
        p = f64x2.add(
          p,
          f64x2.mul(f64x2.splat(load<f64>(weightAt + (<usize>i << 3))), v128.load(powerAt + (<usize>(f + i) << 4))),
        );
      store<f64>(ob + (<usize>b << 3), f64x2.extract_lane(p, 1));
      store<f64>(oa + (<usize>b << 3), f64x2.extract_lane(p, 0));
    }
  }
}

/**
 * exp, log, log10, expm1, tanh, sin, cos and pow in plain IEEE-754 double arithmetic (+, -, *, /, sqrt,
 * which every engine rounds the same) and integer operations on the words of a double: the same bits
 * in every JavaScript engine. Math.exp, Math.cos, `**` and the like are only required to be
 * approximations, and engines differ in the last bit (Chromium 156 and Node 20 for about one argument
 * in ten for exp and pow), so anything that must give the same bits in Node and in the page for a seed
 * (the laughter voice, the laugh planner, Rng.normal) calls these instead.
 *
 * The algorithms are those of fdlibm (Sun Microsystems 1993, via FreeBSD msun and V8's src/base/ieee754:
 * "Permission to use, copy, modify, and distribute this software is freely granted, provided that this
 * notice is preserved"), operation for operation, so each result is the one V8 computed for Math.* up to
 * V8 11 (Node 20): switching a call site from Math.* to these leaves its Node 20 output bit for bit as it
 * was. Errors are below 1 ulp (fdlibm's bound); tests/core/portable-math.test.ts checks the bits against
 * Node's Math.* and the page's digest against Node's.
 */

const F = new Float64Array(1);
const W = new Int32Array(F.buffer);
const LITTLE = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;
const HI = LITTLE ? 1 : 0;
const LO = LITTLE ? 0 : 1;

/** The high 32 bits of x (sign, exponent, top of the mantissa), as a signed int32. */
function high(x: number): number {
  F[0] = x;
  return W[HI];
}
/** The low 32 bits of x, as a signed int32 (use >>> 0 where fdlibm reads them unsigned). */
function low(x: number): number {
  F[0] = x;
  return W[LO];
}
function fromWords(hi: number, lo: number): number {
  W[HI] = hi;
  W[LO] = lo;
  return F[0];
}
function withHigh(x: number, hi: number): number {
  F[0] = x;
  W[HI] = hi;
  return F[0];
}
function withLow(x: number, lo: number): number {
  F[0] = x;
  W[LO] = lo;
  return F[0];
}
/** x * 2^n with one rounding (fdlibm's scalbn). */
function scalbn(xIn: number, n: number): number {
  let x = xIn;
  let hx = high(x);
  let k = (hx & 0x7ff00000) >> 20;
  if (k === 0) {
    if (((hx & 0x7fffffff) | low(x)) === 0) return x;
    x *= 18014398509481984;
    hx = high(x);
    k = ((hx & 0x7ff00000) >> 20) - 54;
  }
  if (k === 0x7ff) return x + x;
  k += n;
  if (k > 0x7fe) return x > 0 ? Number.POSITIVE_INFINITY : Number.NEGATIVE_INFINITY;
  if (k > 0) return withHigh(x, (hx & 0x800fffff) | (k << 20));
  if (k <= -54) return x > 0 ? 0 : -0;
  return withHigh(x, (hx & 0x800fffff) | ((k + 54) << 20)) * 5.551115123125783e-17;
}

/** 2^k for k in [-1022, 1023], exactly (POW2[k + 1022]). */
const POW2: number[] = [];
for (let k = -1022; k <= 1023; k++) POW2.push(fromWords((0x3ff + k) << 20, 0));
/**
 * Thresholds on |x| that stand for fdlibm's tests on the high word ix: ix < h is |x| < bound(h),
 * ix <= h is |x| < bound(h + 1); comparing doubles saves reading the words where the paths are hot.
 */
const bound = (h: number) => fromWords(h, 0);
const B_TINY_EXP = bound(0x3e300000);
const B_HALF_LN2 = bound(0x3fd62e43);
const B_1P5_LN2 = bound(0x3ff0a2b2);
const B_EXP_BIG = bound(0x40862e42);
const B_TINY_TRIG = bound(0x3e400000);
const B_COS_03 = bound(0x3fd33333);
const B_COS_078 = bound(0x3fe90001);
const B_PIO4 = bound(0x3fe921fc);
const B_3PIO4 = bound(0x4002d97c);
const B_PIO2_LO = bound(0x3ff921fb);
const B_PIO2_HI = bound(0x3ff921fc);
const B_MEDIUM = bound(0x413921fc);

const LN2_HI = 0.6931471803691238;
const LN2_LO = 1.9082149292705877e-10;
const INV_LN2 = Math.LOG2E;

/** e^x. */
export function exp(xIn: number): number {
  let x = xIn;
  const P1 = 0.16666666666666602;
  const P2 = -0.0027777777777015593;
  const P3 = 0.00006613756321437934;
  const P4 = -0.0000016533902205465252;
  const P5 = 4.1381367970572385e-8;
  if (Number.isNaN(x)) return x + x;
  const ax = Math.abs(x);
  const xsb = x < 0 ? 1 : 0;
  let hi = 0;
  let lo = 0;
  let k = 0;
  if (ax >= B_EXP_BIG) {
    if (ax === Number.POSITIVE_INFINITY) return xsb === 0 ? x : 0;
    if (x > 709.782712893384) return Number.POSITIVE_INFINITY;
    if (x < -745.1332191019411) return 0;
  }
  if (ax >= B_HALF_LN2) {
    if (ax < B_1P5_LN2) {
      // V8 returns the correctly rounded e for exp(1), which the reduction below misses by one ulp.
      if (x === 1) return Math.E;
      hi = xsb === 0 ? x - LN2_HI : x + LN2_HI;
      lo = xsb === 0 ? LN2_LO : -LN2_LO;
      k = 1 - xsb - xsb;
    } else {
      k = Math.trunc(INV_LN2 * x + (xsb === 0 ? 0.5 : -0.5));
      hi = x - k * LN2_HI;
      lo = k * LN2_LO;
    }
    x = hi - lo;
  } else if (ax < B_TINY_EXP) {
    return 1 + x;
  }
  const t = x * x;
  const c = x - t * (P1 + t * (P2 + t * (P3 + t * (P4 + t * P5))));
  if (k === 0) return 1 - ((x * c) / (c - 2) - x);
  const y = 1 - (lo - (x * c) / (2 - c) - hi);
  if (k >= -1021) {
    if (k === 1024) return y * 2 * 8.98846567431158e307;
    return y * POW2[k + 1022];
  }
  return y * POW2[k + 1000 + 1022] * 9.332636185032189e-302;
}

/** Natural logarithm. */
export function log(xIn: number): number {
  let x = xIn;
  const Lg1 = 0.6666666666666735;
  const Lg2 = 0.3999999999940942;
  const Lg3 = 0.2857142874366239;
  const Lg4 = 0.22222198432149784;
  const Lg5 = 0.1818357216161805;
  const Lg6 = 0.15313837699209373;
  const Lg7 = 0.14798198605116586;
  let hx = high(x);
  let k = 0;
  if (hx < 0x00100000) {
    if (((hx & 0x7fffffff) | low(x)) === 0) return Number.NEGATIVE_INFINITY;
    if (hx < 0) return Number.NaN;
    k -= 54;
    x *= 18014398509481984;
    hx = high(x);
  }
  if (hx >= 0x7ff00000) return x + x;
  k += (hx >> 20) - 1023;
  hx &= 0x000fffff;
  const i = (hx + 0x95f64) & 0x100000;
  x = withHigh(x, hx | (i ^ 0x3ff00000));
  k += i >> 20;
  const f = x - 1;
  if ((0x000fffff & (2 + hx)) < 3) {
    if (f === 0) {
      if (k === 0) return 0;
      return k * LN2_HI + k * LN2_LO;
    }
    const R = f * f * (0.5 - 0.3333333333333333 * f);
    if (k === 0) return f - R;
    return k * LN2_HI - (R - k * LN2_LO - f);
  }
  const s = f / (2 + f);
  const z = s * s;
  const w = z * z;
  const t1 = w * (Lg2 + w * (Lg4 + w * Lg6));
  const t2 = z * (Lg1 + w * (Lg3 + w * (Lg5 + w * Lg7)));
  const R = t2 + t1;
  if (((hx - 0x6147a) | (0x6b851 - hx)) > 0) {
    const hfsq = 0.5 * f * f;
    if (k === 0) return f - (hfsq - s * (hfsq + R));
    return k * LN2_HI - (hfsq - (s * (hfsq + R) + k * LN2_LO) - f);
  }
  if (k === 0) return f - s * (f - R);
  return k * LN2_HI - (s * (f - R) - k * LN2_LO - f);
}

/** Base-10 logarithm. */
export function log10(xIn: number): number {
  let x = xIn;
  let hx = high(x);
  let lx = low(x);
  let k = 0;
  if (hx < 0x00100000) {
    if (((hx & 0x7fffffff) | lx) === 0) return Number.NEGATIVE_INFINITY;
    if (hx < 0) return Number.NaN;
    k -= 54;
    x *= 18014398509481984;
    hx = high(x);
    lx = low(x);
  }
  if (hx >= 0x7ff00000) return x + x;
  if (hx === 0x3ff00000 && lx === 0) return 0;
  k += (hx >> 20) - 1023;
  const i = k >>> 31;
  hx = (hx & 0x000fffff) | ((0x3ff - i) << 20);
  const y = k + i;
  x = fromWords(hx, lx);
  const z = y * 3.694239077158931e-13 + Math.LOG10E * log(x);
  return z + y * 0.30102999566361177;
}

/** e^x - 1, accurate near 0. */
export function expm1(xIn: number): number {
  let x = xIn;
  const Q1 = -0.03333333333333313;
  const Q2 = 0.0015873015872548146;
  const Q3 = -0.0000793650757867488;
  const Q4 = 0.000004008217827329362;
  const Q5 = -2.0109921818362437e-7;
  const hw = high(x);
  const negative = hw < 0;
  const hx = hw & 0x7fffffff;
  if (hx >= 0x4043687a) {
    if (hx >= 0x40862e42) {
      if (hx >= 0x7ff00000) {
        if (((hx & 0xfffff) | low(x)) !== 0) return x + x;
        return negative ? -1 : x;
      }
      if (x > 709.782712893384) return Number.POSITIVE_INFINITY;
    }
    if (negative) return -1;
  }
  let k = 0;
  let c = 0;
  if (hx > 0x3fd62e42) {
    let hi: number;
    let lo: number;
    if (hx < 0x3ff0a2b2) {
      if (!negative) {
        hi = x - LN2_HI;
        lo = LN2_LO;
        k = 1;
      } else {
        hi = x + LN2_HI;
        lo = -LN2_LO;
        k = -1;
      }
    } else {
      k = Math.trunc(INV_LN2 * x + (negative ? -0.5 : 0.5));
      hi = x - k * LN2_HI;
      lo = k * LN2_LO;
    }
    x = hi - lo;
    c = hi - x - lo;
  } else if (hx < 0x3c900000) {
    return x;
  }
  const hfx = 0.5 * x;
  const hxs = x * hfx;
  const r1 = 1 + hxs * (Q1 + hxs * (Q2 + hxs * (Q3 + hxs * (Q4 + hxs * Q5))));
  let t = 3 - r1 * hfx;
  let e = hxs * ((r1 - t) / (6 - x * t));
  if (k === 0) return x - (x * e - hxs);
  const twopk = fromWords((0x3ff00000 + (k << 20)) | 0, 0);
  e = x * (e - c) - c;
  e -= hxs;
  if (k === -1) return 0.5 * (x - e) - 0.5;
  if (k === 1) {
    if (x < -0.25) return -2 * (e - (x + 0.5));
    return 1 + 2 * (x - e);
  }
  let y: number;
  if (k <= -2 || k > 56) {
    y = 1 - (e - x);
    y = k === 1024 ? y * 2 * 8.98846567431158e307 : y * twopk;
    return y - 1;
  }
  if (k < 20) {
    t = fromWords(0x3ff00000 - (0x200000 >> k), 0);
    y = t - (e - x);
    y = y * twopk;
  } else {
    t = fromWords((0x3ff - k) << 20, 0);
    y = x - (e + t);
    y += 1;
    y = y * twopk;
  }
  return y;
}

/** Hyperbolic tangent. */
export function tanh(x: number): number {
  const jx = high(x);
  const ix = jx & 0x7fffffff;
  if (ix >= 0x7ff00000) return jx >= 0 ? 1 / x + 1 : 1 / x - 1;
  let z: number;
  if (ix < 0x40360000) {
    if (ix < 0x3e300000) return x;
    if (ix >= 0x3ff00000) {
      const t = expm1(2 * Math.abs(x));
      z = 1 - 2 / (t + 2);
    } else {
      const t = expm1(-2 * Math.abs(x));
      z = -t / (t + 2);
    }
  } else {
    z = 1;
  }
  return jx >= 0 ? z : -z;
}

// Trigonometry: reduction to [-pi/4, pi/4] (x = n pi/2 + y0 + y1) and the two kernels.

function kernelCos(x: number, y: number): number {
  const C1 = 0.0416666666666666;
  const C2 = -0.001388888888887411;
  const C3 = 0.00002480158728947673;
  const C4 = -2.7557314351390663e-7;
  const C5 = 2.087572321298175e-9;
  const C6 = -1.1359647557788195e-11;
  const ax = Math.abs(x);
  if (ax < B_TINY_TRIG) return 1;
  const z = x * x;
  const r = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
  if (ax < B_COS_03) return 1 - (0.5 * z - (z * r - x * y));
  // fdlibm's qx: |x| / 4 with the low word cleared (a grid of 2^-22 below 0.5, 2^-21 above), exactly.
  const qx =
    ax >= B_COS_078
      ? 0.28125
      : ax < 0.5
        ? Math.floor(ax * 4194304) / 16777216
        : Math.floor(ax * 2097152) / 8388608;
  const hz = 0.5 * z - qx;
  const a = 1 - qx;
  return a - (hz - (z * r - x * y));
}

function kernelSin(x: number, y: number, iy: number): number {
  const S1 = -0.16666666666666632;
  const S2 = 0.00833333333332249;
  const S3 = -0.0001984126982985795;
  const S4 = 0.0000027557313707070068;
  const S5 = -2.5050760253406863e-8;
  const S6 = 1.58969099521155e-10;
  if (Math.abs(x) < B_TINY_TRIG) return x;
  const z = x * x;
  const v = z * x;
  const r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
  if (iy === 0) return x + v * (S1 + z * r);
  return x - (z * (0.5 * y - v * r) - y - v * S1);
}

/** 2/pi in 24-bit chunks (396 hex digits), for the reduction of large arguments. */
const TWO_OVER_PI = [
  0xa2f983, 0x6e4e44, 0x1529fc, 0x2757d1, 0xf534dd, 0xc0db62, 0x95993c, 0x439041, 0xfe5163, 0xabdebb,
  0xc561b7, 0x246e3a, 0x424dd2, 0xe00649, 0x2eea09, 0xd1921c, 0xfe1deb, 0x1cb129, 0xa73ee8, 0x8235f5,
  0x2ebb44, 0x84e99c, 0x7026b4, 0x5f7e41, 0x3991d6, 0x398353, 0x39f49c, 0x845f8b, 0xbdf928, 0x3b1ff8,
  0x97ffde, 0x05980f, 0xef2f11, 0x8b5a0a, 0x6d1f6d, 0x367ecf, 0x27cb09, 0xb74f46, 0x3f669e, 0x5fea2d,
  0x7527ba, 0xc7ebe5, 0xf17b3d, 0x0739f7, 0x8a5292, 0xea6bfb, 0x5fb11f, 0x8d5d08, 0x560330, 0x46fc7b,
  0x6babf0, 0xcfbc20, 0x9af436, 0x1da9e3, 0x91615e, 0xe61b08, 0x659985, 0x5f14a0, 0x68408d, 0xffd880,
  0x4d7327, 0x310606, 0x1556ca, 0x73a8c9, 0x60e27b, 0xc08c6b,
];
/** High words of n pi/2 for n = 1..32 (the medium reduction's cancellation check). */
const NPIO2_HW = [
  0x3ff921fb, 0x400921fb, 0x4012d97c, 0x401921fb, 0x401f6a7a, 0x4022d97c, 0x4025fdbb, 0x402921fb, 0x402c463a,
  0x402f6a7a, 0x4031475c, 0x4032d97c, 0x40346b9c, 0x4035fdbb, 0x40378fdb, 0x403921fb, 0x403ab41b, 0x403c463a,
  0x403dd85a, 0x403f6a7a, 0x40407e4c, 0x4041475c, 0x4042106c, 0x4042d97c, 0x4043a28c, 0x40446b9c, 0x404534ac,
  0x4045fdbb, 0x4046c6cb, 0x40478fdb, 0x404858eb, 0x404921fb,
];
const NPIO2_BOUNDS = new Float64Array(NPIO2_HW.flatMap((h) => [fromWords(h, 0), fromWords(h + 1, 0)]));
/** pi/2 in 24-bit pieces. */
const PIO2 = [
  1.570796251296997, 7.549789415861596e-8, 5.390302529957765e-15, 3.282003415807913e-22,
  1.270655753080676e-29, 1.2293330898111133e-36, 2.7337005381646456e-44, 2.1674168387780482e-51,
];

const TWO24 = 16777216;
const TWON24 = 1 / 16777216;

/**
 * Payne-Hanek reduction of a positive x given as nx 24-bit pieces (x[0] scaled by 2^e0) with 53-bit
 * output precision: y[0] + y[1] = x - n pi/2; returns n mod 8.
 */
function kernelRemPio2(x: number[], y: Float64Array, e0: number, nx: number): number {
  const jk = 4;
  const jp = jk;
  const jx = nx - 1;
  let jv = Math.trunc((e0 - 3) / 24);
  if (jv < 0) jv = 0;
  let q0 = e0 - 24 * (jv + 1);
  const f = new Float64Array(20);
  const q = new Float64Array(20);
  const fq = new Float64Array(20);
  const iq = new Int32Array(20);
  let j = jv - jx;
  const m = jx + jk;
  for (let i = 0; i <= m; i++, j++) f[i] = j < 0 ? 0 : TWO_OVER_PI[j];
  for (let i = 0; i <= jk; i++) {
    let fw = 0;
    for (let jj = 0; jj <= jx; jj++) fw += x[jj] * f[jx + i - jj];
    q[i] = fw;
  }
  let jz = jk;
  let z: number;
  let n: number;
  let ih: number;
  for (;;) {
    let i = 0;
    z = q[jz];
    for (let jj = jz; jj > 0; i++, jj--) {
      const fw = Math.trunc(TWON24 * z);
      iq[i] = Math.trunc(z - TWO24 * fw);
      z = q[jj - 1] + fw;
    }
    z = scalbn(z, q0);
    z -= 8 * Math.floor(z * 0.125);
    n = Math.trunc(z);
    z -= n;
    ih = 0;
    if (q0 > 0) {
      const b = iq[jz - 1] >> (24 - q0);
      n += b;
      iq[jz - 1] -= b << (24 - q0);
      ih = iq[jz - 1] >> (23 - q0);
    } else if (q0 === 0) ih = iq[jz - 1] >> 23;
    else if (z >= 0.5) ih = 2;
    let carry = 0;
    if (ih > 0) {
      n += 1;
      for (let ii = 0; ii < jz; ii++) {
        const v = iq[ii];
        if (carry === 0) {
          if (v !== 0) {
            carry = 1;
            iq[ii] = 0x1000000 - v;
          }
        } else iq[ii] = 0xffffff - v;
      }
      if (q0 === 1) iq[jz - 1] &= 0x7fffff;
      else if (q0 === 2) iq[jz - 1] &= 0x3fffff;
      if (ih === 2) {
        z = 1 - z;
        if (carry !== 0) z -= scalbn(1, q0);
      }
    }
    if (z !== 0) break;
    let any = 0;
    for (let ii = jz - 1; ii >= jk; ii--) any |= iq[ii];
    if (any !== 0) break;
    // Recompute with more terms of 2/pi.
    let k = 1;
    while (jk >= k && iq[jk - k] === 0) k++;
    for (let ii = jz + 1; ii <= jz + k; ii++) {
      f[jx + ii] = TWO_OVER_PI[jv + ii];
      let fw = 0;
      for (let jj = 0; jj <= jx; jj++) fw += x[jj] * f[jx + ii - jj];
      q[ii] = fw;
    }
    jz += k;
  }
  if (z === 0) {
    jz -= 1;
    q0 -= 24;
    while (iq[jz] === 0) {
      jz--;
      q0 -= 24;
    }
  } else {
    z = scalbn(z, -q0);
    if (z >= TWO24) {
      const fw = Math.trunc(TWON24 * z);
      iq[jz] = Math.trunc(z - TWO24 * fw);
      jz += 1;
      q0 += 24;
      iq[jz] = fw;
    } else iq[jz] = Math.trunc(z);
  }
  let fw = scalbn(1, q0);
  for (let i = jz; i >= 0; i--) {
    q[i] = fw * iq[i];
    fw *= TWON24;
  }
  for (let i = jz; i >= 0; i--) {
    let s = 0;
    for (let k = 0; k <= jp && k <= jz - i; k++) s += PIO2[k] * q[i + k];
    fq[jz - i] = s;
  }
  fw = 0;
  for (let i = jz; i >= 0; i--) fw += fq[i];
  y[0] = ih === 0 ? fw : -fw;
  fw = fq[0] - fw;
  for (let i = 1; i <= jz; i++) fw += fq[i];
  y[1] = ih === 0 ? fw : -fw;
  return n & 7;
}

/** remPio2's result: x = n pi/2 + r0 + r1 (module variables: cheaper than a typed array in the page). */
let r0 = 0;
let r1 = 0;
/** kernelRemPio2's output for large arguments. */
const LARGE = new Float64Array(2);

/** x = n pi/2 + r0 + r1 with |r0 + r1| <= pi/4; returns n. */
function remPio2(x: number): number {
  const pio2_1 = 1.5707963267341256;
  const pio2_1t = 6.077100506506192e-11;
  const pio2_2 = 6.077100506303966e-11;
  const pio2_2t = 2.0222662487959506e-21;
  const pio2_3 = 2.0222662487111665e-21;
  const pio2_3t = 8.4784276603689e-32;
  const ax = Math.abs(x);
  if (ax < B_PIO4) {
    r0 = x;
    r1 = 0;
    return 0;
  }
  if (ax < B_3PIO4) {
    const nearPio2 = ax >= B_PIO2_LO && ax < B_PIO2_HI;
    if (x > 0) {
      let z = x - pio2_1;
      if (!nearPio2) {
        r0 = z - pio2_1t;
        r1 = z - r0 - pio2_1t;
      } else {
        z -= pio2_2;
        r0 = z - pio2_2t;
        r1 = z - r0 - pio2_2t;
      }
      return 1;
    }
    let z = x + pio2_1;
    if (!nearPio2) {
      r0 = z + pio2_1t;
      r1 = z - r0 + pio2_1t;
    } else {
      z += pio2_2;
      r0 = z + pio2_2t;
      r1 = z - r0 + pio2_2t;
    }
    return -1;
  }
  if (ax < B_MEDIUM) {
    let t = ax;
    const n = Math.trunc(t * 0.6366197723675814 + 0.5);
    const fn = n;
    let r = t - fn * pio2_1;
    let w = fn * pio2_1t;
    // fdlibm: ix !== NPIO2_HW[n - 1], i.e. |x| is not within the binade slice of n pi/2.
    if (n < 32 && !(ax >= NPIO2_BOUNDS[2 * n - 2] && ax < NPIO2_BOUNDS[2 * n - 1])) {
      r0 = r - w;
    } else {
      const j = (high(x) & 0x7fffffff) >> 20;
      r0 = r - w;
      let i = j - ((high(r0) >> 20) & 0x7ff);
      if (i > 16) {
        t = r;
        w = fn * pio2_2;
        r = t - w;
        w = fn * pio2_2t - (t - r - w);
        r0 = r - w;
        i = j - ((high(r0) >> 20) & 0x7ff);
        if (i > 49) {
          t = r;
          w = fn * pio2_3;
          r = t - w;
          w = fn * pio2_3t - (t - r - w);
          r0 = r - w;
        }
      }
    }
    r1 = r - r0 - w;
    if (x < 0) {
      r0 = -r0;
      r1 = -r1;
      return -n;
    }
    return n;
  }
  const hx = high(x);
  const ix = hx & 0x7fffffff;
  if (ix >= 0x7ff00000) {
    r0 = x - x;
    r1 = r0;
    return 0;
  }
  // Large arguments: |x| as three 24-bit pieces.
  const e0 = (ix >> 20) - 1046;
  let z = fromWords(ix - (e0 << 20), low(x));
  const tx = [0, 0, 0];
  for (let i = 0; i < 2; i++) {
    tx[i] = Math.trunc(z);
    z = (z - tx[i]) * TWO24;
  }
  tx[2] = z;
  let nx = 3;
  while (tx[nx - 1] === 0) nx--;
  const n = kernelRemPio2(tx, LARGE, e0, nx);
  r0 = LARGE[0];
  r1 = LARGE[1];
  if (hx < 0) {
    r0 = -r0;
    r1 = -r1;
    return -n;
  }
  return n;
}

/** Cosine. */
export function cos(x: number): number {
  const ax = Math.abs(x);
  if (ax < B_PIO4) return kernelCos(x, 0);
  if (!(ax < Number.POSITIVE_INFINITY)) return x - x;
  const n = remPio2(x);
  const y0 = r0;
  const y1 = r1;
  switch (n & 3) {
    case 0:
      return kernelCos(y0, y1);
    case 1:
      return -kernelSin(y0, y1, 1);
    case 2:
      return -kernelCos(y0, y1);
    default:
      return kernelSin(y0, y1, 1);
  }
}

/** Sine. */
export function sin(x: number): number {
  const ax = Math.abs(x);
  if (ax < B_PIO4) return kernelSin(x, 0, 0);
  if (!(ax < Number.POSITIVE_INFINITY)) return x - x;
  const n = remPio2(x);
  const y0 = r0;
  const y1 = r1;
  switch (n & 3) {
    case 0:
      return kernelSin(y0, y1, 1);
    case 1:
      return kernelCos(y0, y1);
    case 2:
      return -kernelSin(y0, y1, 1);
    default:
      return -kernelCos(y0, y1);
  }
}

/** x^y with the special cases of ECMAScript's `**` (e.g. (+-1)^(+-Infinity) is NaN). */
export function pow(x: number, y: number): number {
  const L1 = 0.5999999999999946;
  const L2 = 0.4285714285785502;
  const L3 = 0.33333332981837743;
  const L4 = 0.272728123808534;
  const L5 = 0.23066074577556175;
  const L6 = 0.20697501780033842;
  const P1 = 0.16666666666666602;
  const P2 = -0.0027777777777015593;
  const P3 = 0.00006613756321437934;
  const P4 = -0.0000016533902205465252;
  const P5 = 4.1381367970572385e-8;
  const lg2 = Math.LN2;
  const lg2_h = 0.6931471824645996;
  const lg2_l = -1.904654299957768e-9;
  const ovt = 8.008566259537294e-17;
  const cp = 0.9617966939259756;
  const cp_h = 0.9617967009544373;
  const cp_l = -7.028461650952758e-9;
  const ivln2 = Math.LOG2E;
  const ivln2_h = 1.4426950216293335;
  const ivln2_l = 1.9259629911266175e-8;
  const HUGE = Number.POSITIVE_INFINITY;

  const hx = high(x);
  const lx = low(x) >>> 0;
  const hy = high(y);
  const ly = low(y) >>> 0;
  let ix = hx & 0x7fffffff;
  const iy = hy & 0x7fffffff;
  if ((iy | ly) === 0) return 1;
  if (Number.isNaN(x) || Number.isNaN(y)) return Number.NaN;
  // yisint: 0 y not an integer, 1 odd, 2 even (only needed for x < 0).
  let yisint = 0;
  if (hx < 0) {
    if (iy >= 0x43400000) yisint = 2;
    else if (iy >= 0x3ff00000) {
      const k = (iy >> 20) - 0x3ff;
      if (k > 20) {
        const j = ly >>> (52 - k);
        if ((j << (52 - k)) >>> 0 === ly) yisint = 2 - (j & 1);
      } else if (ly === 0) {
        const j = iy >> (20 - k);
        if (j << (20 - k) === iy) yisint = 2 - (j & 1);
      }
    }
  }
  if (ly === 0) {
    if (iy === 0x7ff00000) {
      if (((ix - 0x3ff00000) | lx) === 0) return Number.NaN;
      if (ix >= 0x3ff00000) return hy >= 0 ? y : 0;
      return hy < 0 ? -y : 0;
    }
    if (iy === 0x3ff00000) return hy < 0 ? 1 / x : x;
    if (hy === 0x40000000) return x * x;
    if (hy === 0x3fe00000 && hx >= 0) return Math.sqrt(x);
  }
  let ax = Math.abs(x);
  if (lx === 0 && (ix === 0x7ff00000 || ix === 0 || ix === 0x3ff00000)) {
    let z = ax;
    if (hy < 0) z = 1 / z;
    if (hx < 0) {
      if (((ix - 0x3ff00000) | yisint) === 0) z = Number.NaN;
      else if (yisint === 1) z = -z;
    }
    return z;
  }
  let n = (hx >>> 31) - 1;
  if ((n | yisint) === 0) return Number.NaN;
  let s = 1;
  if ((n | (yisint - 1)) === 0) s = -1;
  let t1: number;
  let t2: number;
  if (iy > 0x41e00000) {
    if (iy > 0x43f00000) {
      if (ix <= 0x3fefffff) return hy < 0 ? HUGE : 0;
      if (ix >= 0x3ff00000) return hy > 0 ? HUGE : 0;
    }
    if (ix < 0x3fefffff) return hy < 0 ? s * HUGE : s * 0;
    if (ix > 0x3ff00000) return hy > 0 ? s * HUGE : s * 0;
    const t = ax - 1;
    const w = t * t * (0.5 - t * (0.3333333333333333 - t * 0.25));
    const u = ivln2_h * t;
    const v = t * ivln2_l - w * ivln2;
    t1 = withLow(u + v, 0);
    t2 = v - (t1 - u);
  } else {
    n = 0;
    if (ix < 0x00100000) {
      ax *= 9007199254740992;
      n -= 53;
      ix = high(ax);
    }
    n += (ix >> 20) - 0x3ff;
    const j = ix & 0x000fffff;
    ix = j | 0x3ff00000;
    let k: number;
    if (j <= 0x3988e) k = 0;
    else if (j < 0xbb67a) k = 1;
    else {
      k = 0;
      n += 1;
      ix -= 0x00100000;
    }
    ax = withHigh(ax, ix);
    const bp = k === 0 ? 1 : 1.5;
    const dp_h = k === 0 ? 0 : 0.5849624872207642;
    const dp_l = k === 0 ? 0 : 1.350039202129749e-8;
    let u = ax - bp;
    let v = 1 / (ax + bp);
    const ss = u * v;
    const s_h = withLow(ss, 0);
    let t_h = fromWords(((ix >> 1) | 0x20000000) + 0x00080000 + (k << 18), 0);
    let t_l = ax - (t_h - bp);
    const s_l = v * (u - s_h * t_h - s_h * t_l);
    let s2 = ss * ss;
    let r = s2 * s2 * (L1 + s2 * (L2 + s2 * (L3 + s2 * (L4 + s2 * (L5 + s2 * L6)))));
    r += s_l * (s_h + ss);
    s2 = s_h * s_h;
    t_h = withLow(3 + s2 + r, 0);
    t_l = r - (t_h - 3 - s2);
    u = s_h * t_h;
    v = s_l * t_h + t_l * ss;
    const p_h = withLow(u + v, 0);
    const p_l = v - (p_h - u);
    const z_h = cp_h * p_h;
    const z_l = cp_l * p_h + p_l * cp + dp_l;
    const t = n;
    t1 = withLow(z_h + z_l + dp_h + t, 0);
    t2 = z_l - (t1 - t - dp_h - z_h);
  }
  const y1 = withLow(y, 0);
  const p_l = (y - y1) * t1 + y * t2;
  let p_h = y1 * t1;
  let z = p_l + p_h;
  const j = high(z);
  const i = low(z);
  if (j >= 0x40900000) {
    if (((j - 0x40900000) | i) !== 0) return s * HUGE;
    if (p_l + ovt > z - p_h) return s * HUGE;
  } else if ((j & 0x7fffffff) >= 0x4090cc00) {
    if (((j - 0xc090cc00) | i) !== 0) return s * 0;
    if (p_l <= z - p_h) return s * 0;
  }
  const ij = j & 0x7fffffff;
  let k = (ij >> 20) - 0x3ff;
  n = 0;
  if (ij > 0x3fe00000) {
    n = j + (0x00100000 >> (k + 1));
    k = ((n & 0x7fffffff) >> 20) - 0x3ff;
    const t = fromWords(n & ~(0x000fffff >> k), 0);
    n = ((n & 0x000fffff) | 0x00100000) >> (20 - k);
    if (j < 0) n = -n;
    p_h -= t;
  }
  const t = withLow(p_l + p_h, 0);
  const u = t * lg2_h;
  const v = (p_l - (t - p_h)) * lg2 + t * lg2_l;
  z = u + v;
  const w = v - (z - u);
  const tt = z * z;
  const tz = z - tt * (P1 + tt * (P2 + tt * (P3 + tt * (P4 + tt * P5))));
  // V8's reading of fdlibm (its Math.pow up to V8 11): the correction term inside the division.
  const r = (z * tz) / (tz - 2 - (w + z * w));
  z = 1 - (r - z);
  const hz = high(z) + (n << 20);
  if (hz >> 20 <= 0) z = scalbn(z, n);
  else z = withHigh(z, hz);
  return s * z;
}

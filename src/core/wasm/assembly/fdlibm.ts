/**
 * fdlibm's exp and log for the WebAssembly kernels (voice/wasm, models/wasm-train), operation for
 * operation as core/portable-math.ts: the same bits as the JS path's portable exp and log (and V8's
 * Math.exp and Math.log up to V8 11, Node 20). Inlined into each kernel rather than imported from the
 * host, whose Math.exp costs more per call than the arithmetic. Checked in tests/voice/voice-kernel.test.ts
 * and tests/models/train-kernels.test.ts.
 */

@inline export function high(x: f64): i32 {
  return <i32>(reinterpret<u64>(x) >> 32);
}
@inline export function low(x: f64): i32 {
  return <i32>reinterpret<u64>(x);
}
@inline export function fromWords(hi: i32, lo: i32): f64 {
  return reinterpret<f64>((<u64><u32>hi << 32) | <u64><u32>lo);
}
@inline export function withHigh(x: f64, hi: i32): f64 {
  return reinterpret<f64>((<u64><u32>hi << 32) | (reinterpret<u64>(x) & 0xffffffff));
}

export const LN2_HI: f64 = 0.6931471803691238;
export const LN2_LO: f64 = 1.9082149292705877e-10;
const INV_LN2: f64 = 1.4426950408889634;

/** fdlibm exp (portable-math.ts exp). */
export function fdExp(xIn: f64): f64 {
  let x = xIn;
  const P1: f64 = 0.16666666666666602;
  const P2: f64 = -0.0027777777777015593;
  const P3: f64 = 0.00006613756321437934;
  const P4: f64 = -0.0000016533902205465252;
  const P5: f64 = 4.1381367970572385e-8;
  if (isNaN(x)) return x + x;
  const ax = Math.abs(x);
  const xsb: i32 = x < 0 ? 1 : 0;
  let hi: f64 = 0;
  let lo: f64 = 0;
  let k: i32 = 0;
  if (ax >= fromWords(0x40862e42, 0)) {
    if (ax == Infinity) return xsb == 0 ? x : 0;
    if (x > 709.782712893384) return Infinity;
    if (x < -745.1332191019411) return 0;
  }
  if (ax >= fromWords(0x3fd62e43, 0)) {
    if (ax < fromWords(0x3ff0a2b2, 0)) {
      if (x == 1) return 2.718281828459045;
      hi = xsb == 0 ? x - LN2_HI : x + LN2_HI;
      lo = xsb == 0 ? LN2_LO : -LN2_LO;
      k = 1 - xsb - xsb;
    } else {
      k = <i32>Math.trunc(INV_LN2 * x + (xsb == 0 ? 0.5 : -0.5));
      hi = x - <f64>k * LN2_HI;
      lo = <f64>k * LN2_LO;
    }
    x = hi - lo;
  } else if (ax < fromWords(0x3e300000, 0)) {
    return 1 + x;
  }
  const t = x * x;
  const c = x - t * (P1 + t * (P2 + t * (P3 + t * (P4 + t * P5))));
  if (k == 0) return 1 - ((x * c) / (c - 2) - x);
  const y = 1 - (lo - (x * c) / (2 - c) - hi);
  if (k >= -1021) {
    if (k == 1024) return y * 2 * 8.98846567431158e307;
    return y * fromWords((0x3ff + k) << 20, 0);
  }
  return y * fromWords((0x3ff + k + 1000) << 20, 0) * 9.332636185032189e-302;
}

/** fdlibm log (portable-math.ts log). */
export function fdLog(xIn: f64): f64 {
  let x = xIn;
  const Lg1: f64 = 0.6666666666666735;
  const Lg2: f64 = 0.3999999999940942;
  const Lg3: f64 = 0.2857142874366239;
  const Lg4: f64 = 0.22222198432149784;
  const Lg5: f64 = 0.1818357216161805;
  const Lg6: f64 = 0.15313837699209373;
  const Lg7: f64 = 0.14798198605116586;
  let hx = high(x);
  let k: i32 = 0;
  if (hx < 0x00100000) {
    if (((hx & 0x7fffffff) | low(x)) == 0) return -Infinity;
    if (hx < 0) return NaN;
    k -= 54;
    x *= 18014398509481984.0;
    hx = high(x);
  }
  if (hx >= 0x7ff00000) return x + x;
  k += (hx >> 20) - 1023;
  hx &= 0x000fffff;
  const i = (hx + 0x95f64) & 0x100000;
  x = withHigh(x, hx | (i ^ 0x3ff00000));
  k += i >> 20;
  const f = x - 1;
  const dk = <f64>k;
  if ((0x000fffff & (2 + hx)) < 3) {
    if (f == 0) {
      if (k == 0) return 0;
      return dk * LN2_HI + dk * LN2_LO;
    }
    const R = f * f * (0.5 - 0.3333333333333333 * f);
    if (k == 0) return f - R;
    return dk * LN2_HI - (R - dk * LN2_LO - f);
  }
  const s = f / (2 + f);
  const z = s * s;
  const w = z * z;
  const t1 = w * (Lg2 + w * (Lg4 + w * Lg6));
  const t2 = z * (Lg1 + w * (Lg3 + w * (Lg5 + w * Lg7)));
  const R = t2 + t1;
  if (((hx - 0x6147a) | (0x6b851 - hx)) > 0) {
    const hfsq = 0.5 * f * f;
    if (k == 0) return f - (hfsq - s * (hfsq + R));
    return dk * LN2_HI - (hfsq - (s * (hfsq + R) + dk * LN2_LO) - f);
  }
  if (k == 0) return f - s * (f - R);
  return dk * LN2_HI - (s * (f - R) - dk * LN2_LO - f);
}

/** exp of a logit minus its row's maximum: the maximum itself (d = 0) gives 1 without the call, as fdExp would. */
@inline
export function expShifted(d: f64): f64 {
  return d == 0 ? 1.0 : fdExp(d);
}

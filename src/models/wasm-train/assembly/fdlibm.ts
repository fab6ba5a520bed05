/**
 * fdlibm's exp and log for the training kernels, operation for operation as core/portable-math.ts (V8's
 * Math.exp and Math.log up to V8 11, Node 20, which runs the training; tests/models/train-kernels.test.ts
 * checks them against Math.*).
 */
/**
 * fdlibm's exp, operation for operation as core/portable-math.ts exp (V8's Math.exp up to V8 11, Node 20,
 * which runs the training): inlined here, since a call out to the host's Math.exp costs more than the
 * arithmetic (tests/models/train-kernels.test.ts checks it against Math.exp).
 */
export function fdExp(xIn: f64): f64 {
  let x = xIn;
  if (x != x) return x + x;
  const ax = Math.abs(x);
  const xsb: i32 = x < 0 ? 1 : 0;
  let hi = 0.0;
  let lo = 0.0;
  let k: i32 = 0;
  if (ax >= reinterpret<f64>(<u64>0x40862e42 << 32)) {
    if (ax == Infinity) return xsb == 0 ? x : 0;
    if (x > 709.782712893384) return Infinity;
    if (x < -745.1332191019411) return 0;
  }
  if (ax >= reinterpret<f64>(<u64>0x3fd62e43 << 32)) {
    if (ax < reinterpret<f64>(<u64>0x3ff0a2b2 << 32)) {
      if (x == 1) return Math.E;
      hi = xsb == 0 ? x - 0.6931471803691238 : x + 0.6931471803691238;
      lo = xsb == 0 ? 1.9082149292705877e-10 : -1.9082149292705877e-10;
      k = 1 - xsb - xsb;
    } else {
      k = <i32>Math.trunc(Math.LOG2E * x + (xsb == 0 ? 0.5 : -0.5));
      hi = x - <f64>k * 0.6931471803691238;
      lo = <f64>k * 1.9082149292705877e-10;
    }
    x = hi - lo;
  } else if (ax < reinterpret<f64>(<u64>0x3e300000 << 32)) {
    return 1 + x;
  }
  const t = x * x;
  const c =
    x -
    t *
      (0.16666666666666602 +
        t * (-0.0027777777777015593 + t * (0.00006613756321437934 + t * (-0.0000016533902205465252 + t * 4.1381367970572385e-8))));
  if (k == 0) return 1 - ((x * c) / (c - 2) - x);
  const y = 1 - (lo - (x * c) / (2 - c) - hi);
  if (k >= -1021) {
    if (k == 1024) return y * 2 * 8.98846567431158e307;
    return y * reinterpret<f64>(<u64>(0x3ff + k) << 52);
  }
  return y * reinterpret<f64>(<u64>(0x3ff + k + 1000) << 52) * 9.332636185032189e-302;
}

/** fdlibm's log, operation for operation as core/portable-math.ts log. */
export function fdLog(xIn: f64): f64 {
  let x = xIn;
  let hx = <i32>(reinterpret<u64>(x) >> 32);
  let k: i32 = 0;
  if (hx < 0x00100000) {
    if (((hx & 0x7fffffff) | <i32>(<u32>reinterpret<u64>(x))) == 0) return -Infinity;
    if (hx < 0) return NaN;
    k -= 54;
    x *= 18014398509481984;
    hx = <i32>(reinterpret<u64>(x) >> 32);
  }
  if (hx >= 0x7ff00000) return x + x;
  k += (hx >> 20) - 1023;
  hx &= 0x000fffff;
  const i = (hx + 0x95f64) & 0x100000;
  x = reinterpret<f64>((reinterpret<u64>(x) & 0xffffffff) | (<u64>(<u32>(hx | (i ^ 0x3ff00000))) << 32));
  k += i >> 20;
  const f = x - 1;
  const dk = <f64>k;
  if ((0x000fffff & (2 + hx)) < 3) {
    if (f == 0) {
      if (k == 0) return 0;
      return dk * 0.6931471803691238 + dk * 1.9082149292705877e-10;
    }
    const R = f * f * (0.5 - 0.3333333333333333 * f);
    if (k == 0) return f - R;
    return dk * 0.6931471803691238 - (R - dk * 1.9082149292705877e-10 - f);
  }
  const s = f / (2 + f);
  const z = s * s;
  const w = z * z;
  const t1 = w * (0.3999999999940942 + w * (0.22222198432149784 + w * 0.15313837699209373));
  const t2 = z * (0.6666666666666735 + w * (0.2857142874366239 + w * (0.1818357216161805 + w * 0.14798198605116586)));
  const R = t2 + t1;
  if (((hx - 0x6147a) | (0x6b851 - hx)) > 0) {
    const hfsq = 0.5 * f * f;
    if (k == 0) return f - (hfsq - s * (hfsq + R));
    return dk * 0.6931471803691238 - (hfsq - (s * (hfsq + R) + dk * 1.9082149292705877e-10) - f);
  }
  if (k == 0) return f - s * (f - R);
  return dk * 0.6931471803691238 - (s * (f - R) - dk * 1.9082149292705877e-10 - f);
}

/** The two functions for the test against the host's Math.exp and Math.log. */
@inline
export function expShifted(d: f64): f64 {
  return d == 0 ? 1.0 : fdExp(d);
}

/**
 * AssemblyScript source of the laughter voice's WebAssembly kernel (built by `npm run build:wasm` into
 * ../voice-wasm.ts): the per-sample loop of render-voice.ts (glottal source, noise, the 5-resonator
 * cascade, nareal branch, noise floor) and the calibration's two per-sample loops (the Kaiser-weighted
 * mean squares of analysis/praat-intensity.ts frameDb without the mean subtraction, and
 * planner/render-laugh-audio.ts applyGain), line for line. Its exp, log, cos and sin are
 * core/portable-math.ts's fdlibm algorithms operation for operation, and its normal draws Rng.normal's
 * polar method on sfc32 (core/prng.ts), so with the same f64 operations in the same order (WebAssembly
 * never fuses or reorders floating point) it gives the JS loops' samples bit for bit.
 * All addresses are byte offsets into the module's memory, laid out by the host (../../voice-kernel.ts).
 */

import { fdExp, fdLog, fromWords, high } from '../../../core/wasm/assembly/fdlibm';

// ---- core/portable-math.ts (fdlibm): cos here, exp and log in core/wasm/assembly/fdlibm.ts ----

function kernelCos(x: f64, y: f64): f64 {
  const C1: f64 = 0.0416666666666666;
  const C2: f64 = -0.001388888888887411;
  const C3: f64 = 0.00002480158728947673;
  const C4: f64 = -2.7557314351390663e-7;
  const C5: f64 = 2.087572321298175e-9;
  const C6: f64 = -1.1359647557788195e-11;
  const ax = Math.abs(x);
  if (ax < fromWords(0x3e400000, 0)) return 1;
  const z = x * x;
  const r = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
  if (ax < fromWords(0x3fd33333, 0)) return 1 - (0.5 * z - (z * r - x * y));
  const qx: f64 =
    ax >= fromWords(0x3fe90001, 0)
      ? 0.28125
      : ax < 0.5
        ? Math.floor(ax * 4194304.0) / 16777216.0
        : Math.floor(ax * 2097152.0) / 8388608.0;
  const hz = 0.5 * z - qx;
  const a = 1 - qx;
  return a - (hz - (z * r - x * y));
}

function kernelSin(x: f64, y: f64, iy: i32): f64 {
  const S1: f64 = -0.16666666666666632;
  const S2: f64 = 0.00833333333332249;
  const S3: f64 = -0.0001984126982985795;
  const S4: f64 = 0.0000027557313707070068;
  const S5: f64 = -2.5050760253406863e-8;
  const S6: f64 = 1.58969099521155e-10;
  if (Math.abs(x) < fromWords(0x3e400000, 0)) return x;
  const z = x * x;
  const v = z * x;
  const r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
  if (iy == 0) return x + v * (S1 + z * r);
  return x - (z * (0.5 * y - v * r) - y - v * S1);
}

/** High words of n pi/2 for n = 1..32 (the medium reduction's cancellation check). */
const NPIO2_HW = memory.data<i32>([
  0x3ff921fb, 0x400921fb, 0x4012d97c, 0x401921fb, 0x401f6a7a, 0x4022d97c, 0x4025fdbb, 0x402921fb, 0x402c463a,
  0x402f6a7a, 0x4031475c, 0x4032d97c, 0x40346b9c, 0x4035fdbb, 0x40378fdb, 0x403921fb, 0x403ab41b, 0x403c463a,
  0x403dd85a, 0x403f6a7a, 0x40407e4c, 0x4041475c, 0x4042106c, 0x4042d97c, 0x4043a28c, 0x40446b9c, 0x404534ac,
  0x4045fdbb, 0x4046c6cb, 0x40478fdb, 0x404858eb, 0x404921fb,
]);

let r0: f64 = 0;
let r1: f64 = 0;
/** Set when a cosine's argument needed the Payne-Hanek reduction, which is not ported: the host then runs the JS loop. */
let tooLarge: bool = false;

/** x = n pi/2 + r0 + r1 for finite |x| below 2^19 pi/2 (portable-math.ts remPio2 without the Payne-Hanek branch). */
function remPio2(x: f64): i32 {
  const pio2_1: f64 = 1.5707963267341256;
  const pio2_1t: f64 = 6.077100506506192e-11;
  const pio2_2: f64 = 6.077100506303966e-11;
  const pio2_2t: f64 = 2.0222662487959506e-21;
  const pio2_3: f64 = 2.0222662487111665e-21;
  const pio2_3t: f64 = 8.4784276603689e-32;
  const ax = Math.abs(x);
  if (ax < fromWords(0x3fe921fc, 0)) {
    r0 = x;
    r1 = 0;
    return 0;
  }
  if (ax < fromWords(0x4002d97c, 0)) {
    const nearPio2 = ax >= fromWords(0x3ff921fb, 0) && ax < fromWords(0x3ff921fc, 0);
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
  if (ax >= fromWords(0x413921fc, 0)) {
    tooLarge = true;
    r0 = 0;
    r1 = 0;
    return 0;
  }
  let t = ax;
  const n = <i32>Math.trunc(t * 0.6366197723675814 + 0.5);
  const fn = <f64>n;
  let r = t - fn * pio2_1;
  let w = fn * pio2_1t;
  let hw: i32 = 0;
  if (n < 32) hw = load<i32>(NPIO2_HW + (<usize>(n - 1) << 2));
  if (n < 32 && !(ax >= fromWords(hw, 0) && ax < fromWords(hw + 1, 0))) {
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

function pcos(x: f64): f64 {
  const ax = Math.abs(x);
  if (ax < fromWords(0x3fe921fc, 0)) return kernelCos(x, 0);
  if (!(ax < Infinity)) return x - x;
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

// ---- core/prng.ts: sfc32 and the polar normal ----

let sa: i32 = 0;
let sb: i32 = 0;
let sc: i32 = 0;
let sd: i32 = 0;
let hasSpare: bool = false;
let spare: f64 = 0;

@inline function nextU32(): u32 {
  const t = sa + sb + sd;
  sd = sd + 1;
  sa = sb ^ <i32>(<u32>sb >> 9);
  sb = sc + (sc << 3);
  sc = ((sc << 21) | <i32>(<u32>sc >> 11)) + t;
  return <u32>t;
}

@inline function nextUniform(): f64 {
  const hi = nextU32() >> 5;
  const lo = nextU32() >> 6;
  return (<f64>hi * 67108864.0 + <f64>lo) / 9007199254740992.0;
}

function normal(): f64 {
  if (hasSpare) {
    hasSpare = false;
    return spare;
  }
  let u: f64 = 0;
  let v: f64 = 0;
  let s: f64 = 0;
  do {
    u = 2 * nextUniform() - 1;
    v = 2 * nextUniform() - 1;
    s = u * u + v * v;
  } while (s >= 1 || s == 0);
  const f = Math.sqrt((-2 * fdLog(s)) / s);
  spare = v * f;
  hasSpare = true;
  return u * f;
}

/** Samples per block of the sample loop (its scratch: 4 f64 and an i32 each). */
const BLOCK = 256;

export function blockSize(): i32 {
  return BLOCK;
}

// ---- voice/filters.ts resonatorCoefs ----

let ra: f64 = 0;
let rb: f64 = 0;
let rc: f64 = 0;

@inline function resonator(f: f64, bw: f64, fs: f64): void {
  const c = -fdExp((-2 * Math.PI * bw) / fs);
  const b = 2 * fdExp((-Math.PI * bw) / fs) * pcos((2 * Math.PI * f) / fs);
  ra = 1 - b - c;
  rb = b;
  rc = c;
}

/**
 * render-voice.ts's sample loop. `ctl`: av, ah, an, f0 (nCtl f64 each) then fm (6 nCtl f64);
 * `par` (f64): fs, cr, tp, tn, jitter, shimmer, breathiness, preEmphasis, noise floor, output gain,
 * then the F4 and F5 coefficients (A, B, C each); `ne`: nNe x (A, B, C, gain, state1, state2) f64;
 * `rng`: sfc32's words (i32 x 4), spare flag (i32), pad, spare (f64). Writes nS f32 at `out`, the
 * Rng state back at `rng`, and returns the noise word; `work` holds BLOCK x 36 bytes of scratch; when a cosine's argument was beyond the
 * ported reduction (`failed()`), the output and state are not to be used.
 */
export function render(nS: i32, nCtl: i32, ctl: usize, par: usize, ne: usize, nNe: i32, rng: usize, out: usize, xs: i32, work: usize): i32 {
  const frames = work + (<usize>BLOCK << 5);
  const av = ctl;
  const ah = ctl + (<usize>nCtl << 3);
  const an = ctl + (<usize>nCtl << 4);
  const f0 = ctl + (<usize>nCtl << 3) * 3;
  const fm = ctl + (<usize>nCtl << 5);
  const fs = load<f64>(par);
  const cr = load<f64>(par, 8);
  const tp = load<f64>(par, 16);
  const tn = load<f64>(par, 24);
  const jitter = load<f64>(par, 32);
  const shimmer = load<f64>(par, 40);
  const breathiness = load<f64>(par, 48);
  const preEmphasis = load<f64>(par, 56);
  const floor = load<f64>(par, 64);
  const outputGain = load<f64>(par, 72);
  const a3 = load<f64>(par, 80);
  const b3 = load<f64>(par, 88);
  const c3 = load<f64>(par, 96);
  const a4 = load<f64>(par, 104);
  const b4 = load<f64>(par, 112);
  const c4 = load<f64>(par, 120);
  tooLarge = false;
  sa = load<i32>(rng);
  sb = load<i32>(rng, 4);
  sc = load<i32>(rng, 8);
  sd = load<i32>(rng, 12);
  hasSpare = load<i32>(rng, 16) != 0;
  spare = load<f64>(rng, 24);
  const tpn = tp + tn;
  const tn2 = 2 * tn;
  const u32: f64 = 2.3283064365386963e-10;
  const fsOver2000 = fs / 2000;
  const lastK = <f64>(nCtl - 2);
  let phase: f64 = 0;
  let periodScale: f64 = 1;
  let ampScale: f64 = 1;
  let gPrev: f64 = 0;
  let nPrev: f64 = 0;
  let w32: u32 = <u32>xs;
  let ctlK: i32 = -1;
  let srcK: i32 = -1;
  let step: f64 = 0;
  let f0Comp: f64 = 0;
  let a0: f64 = 0;
  let b0: f64 = 0;
  let c0: f64 = 0;
  let a1: f64 = 0;
  let b1: f64 = 0;
  let c1: f64 = 0;
  let a2: f64 = 0;
  let b2: f64 = 0;
  let c2: f64 = 0;
  let y0: f64 = 0;
  let z0: f64 = 0;
  let y1: f64 = 0;
  let z1: f64 = 0;
  let y2: f64 = 0;
  let z2: f64 = 0;
  let y3: f64 = 0;
  let z3: f64 = 0;
  let y4: f64 = 0;
  let z4: f64 = 0;
  let avK: f64 = 0;
  let avD: f64 = 0;
  let ahK: f64 = 0;
  let ahD: f64 = 0;
  let anK: f64 = 0;
  let anD: f64 = 0;
  // In blocks: the source of a block first, then its filters (the same operations on the same values;
  // two shorter dependency chains overlap where one long one per sample stalls).
  for (let s0 = 0; s0 < nS; s0 += BLOCK) {
    const s1 = s0 + BLOCK < nS ? s0 + BLOCK : nS;
    for (let s = s0; s < s1; s++) {
      const x = (<f64>s / fs) * cr;
      const kf = Math.min(lastK, Math.floor(x));
      const k = <i32>kf;
      const fr = x - kf;
      if (k != srcK) {
        srcK = k;
        const ko = <usize>k << 3;
        const f0k = load<f64>(f0 + ko);
        step = f0k / fs;
        f0Comp = Math.sqrt(200 / f0k);
        avK = load<f64>(av + ko);
        avD = load<f64>(av + ko, 8) - avK;
        ahK = load<f64>(ah + ko);
        ahD = load<f64>(ah + ko, 8) - ahK;
        anK = load<f64>(an + ko);
        anD = load<f64>(an + ko, 8) - anK;
      }
      const a = avK + fr * avD;
      const h = ahK + fr * ahD;
      const nz = anK + fr * anD;
      phase += step * periodScale;
      if (phase >= 1) {
        phase -= 1;
        periodScale = 1 / (1 + jitter * normal());
        ampScale = Math.max(0.2, 1 + shimmer * normal());
      }
      const g: f64 =
        phase < tp ? 0.5 - 0.5 * pcos((Math.PI * phase) / tp) : phase < tpn ? pcos((Math.PI * (phase - tp)) / tn2) : 0;
      const dg = (g - gPrev) * fsOver2000 * f0Comp;
      gPrev = g;
      w32 ^= w32 << 13;
      w32 ^= w32 >> 17;
      w32 ^= w32 << 5;
      const noise = <f64>w32 * u32 * 2 - 1;
      const white = noise - preEmphasis * nPrev;
      nPrev = noise;
      const w = work + (<usize>(s - s0) << 5);
      store<f64>(w, a * ampScale * dg + white * (h + a * breathiness * (g > 0 ? 1.0 : 0.3)));
      store<f64>(w, white, 8);
      store<f64>(w, nz, 16);
      w32 ^= w32 << 13;
      w32 ^= w32 >> 17;
      w32 ^= w32 << 5;
      store<f64>(w, <f64>w32 * u32 * 2 - 1, 24);
      store<i32>(frames + (<usize>(s - s0) << 2), k);
    }
    for (let s = s0; s < s1; s++) {
      const k = load<i32>(frames + (<usize>(s - s0) << 2));
      if (k != ctlK) {
        const o = fm + (<usize>k * 48);
        const p = fm + (<usize>ctlK * 48);
        if (
          ctlK < 0 ||
          load<f64>(o) != load<f64>(p) ||
          load<f64>(o, 8) != load<f64>(p, 8) ||
          load<f64>(o, 16) != load<f64>(p, 16) ||
          load<f64>(o, 24) != load<f64>(p, 24) ||
          load<f64>(o, 32) != load<f64>(p, 32) ||
          load<f64>(o, 40) != load<f64>(p, 40)
        ) {
          resonator(load<f64>(o), load<f64>(o, 24), fs);
          a0 = ra;
          b0 = rb;
          c0 = rc;
          resonator(load<f64>(o, 8), load<f64>(o, 32), fs);
          a1 = ra;
          b1 = rb;
          c1 = rc;
          resonator(load<f64>(o, 16), load<f64>(o, 40), fs);
          a2 = ra;
          b2 = rb;
          c2 = rc;
        }
        ctlK = k;
      }
      const w = work + (<usize>(s - s0) << 5);
      const v = load<f64>(w);
      const q0 = a0 * v + b0 * y0 + c0 * z0;
      z0 = y0;
      y0 = q0;
      const q1 = a1 * q0 + b1 * y1 + c1 * z1;
      z1 = y1;
      y1 = q1;
      const q2 = a2 * q1 + b2 * y2 + c2 * z2;
      z2 = y2;
      y2 = q2;
      const q3 = a3 * q2 + b3 * y3 + c3 * z3;
      z3 = y3;
      y3 = q3;
      const q4 = a4 * q3 + b4 * y4 + c4 * z4;
      z4 = y4;
      y4 = q4;
      let y = q4;
      const nz = load<f64>(w, 16);
      if (nz > 1e-7) {
        const white = load<f64>(w, 8);
        let sum: f64 = 0;
        for (let j = 0; j < nNe; j++) {
          const e = ne + <usize>j * 48;
          const yj = load<f64>(e) * white + load<f64>(e, 8) * load<f64>(e, 32) + load<f64>(e, 16) * load<f64>(e, 40);
          store<f64>(e, load<f64>(e, 32), 40);
          store<f64>(e, yj, 32);
          sum = j == 0 ? load<f64>(e, 24) * yj : sum + load<f64>(e, 24) * yj;
        }
        y += nz * sum;
      }
      store<f32>(out + (<usize>s << 2), <f32>(y * outputGain + floor * load<f64>(w, 24)));
    }
  }
  store<i32>(rng, sa);
  store<i32>(rng, sb, 4);
  store<i32>(rng, sc, 8);
  store<i32>(rng, sd, 12);
  store<i32>(rng, hasSpare ? 1 : 0, 16);
  store<f64>(rng, spare, 24);
  return <i32>w32;
}

/**
 * praat-intensity.ts IntensityWindow.frameDb's mean square over weights without the mean subtraction,
 * before its logarithm: per frame k (window centred on sample centres[k], clipped to [0, n - 1]),
 * sum x^2 w / sum w / 4e-10 at out[k]; x is f32 (as the host's Float64Array copy of it holds).
 * The four interleaved sums are two f64x2 lanes each: the same additions in the same order.
 */
export function intensity(x: usize, n: i32, nFrames: i32, centres: usize, half: i32, weights: usize, weightSum: f64, out: usize): void {
  for (let k = 0; k < nFrames; k++) {
    const centre0 = load<i32>(centres + (<usize>k << 2));
    let lo = centre0 - half;
    let hi = centre0 + half;
    if (lo < 0) lo = 0;
    if (hi > n - 1) hi = n - 1;
    const off = half - centre0;
    let acc01 = f64x2.splat(0);
    let acc23 = f64x2.splat(0);
    let i = lo;
    for (; i + 3 <= hi; i += 4) {
      const v = v128.load(x + (<usize>i << 2));
      const p01 = f64x2.promote_low_f32x4(v);
      const p23 = f64x2.promote_low_f32x4(v128.shuffle<i32>(v, v, 2, 3, 0, 1));
      const w = weights + (<usize>(i + off) << 3);
      acc01 = f64x2.add(acc01, f64x2.mul(f64x2.mul(p01, p01), v128.load(w)));
      acc23 = f64x2.add(acc23, f64x2.mul(f64x2.mul(p23, p23), v128.load(w, 16)));
    }
    let a0 = f64x2.extract_lane(acc01, 0);
    const a1 = f64x2.extract_lane(acc01, 1);
    const a2 = f64x2.extract_lane(acc23, 0);
    const a3 = f64x2.extract_lane(acc23, 1);
    for (; i <= hi; i++) {
      const p = <f64>load<f32>(x + (<usize>i << 2));
      a0 += p * p * load<f64>(weights + (<usize>(i + off) << 3));
    }
    const sxw = a0 + a1 + (a2 + a3);
    let sw = weightSum;
    if (lo != centre0 - half || hi != centre0 + half) {
      sw = 0;
      for (let j = lo; j <= hi; j++) sw += load<f64>(weights + (<usize>(j + off) << 3));
    }
    store<f64>(out + (<usize>k << 3), sxw / sw / 4e-10);
  }
}

/** render-laugh-audio.ts applyGain: x[s] *= the linear gain lin (n frames at fps) interpolated at s / fs. */
export function applyGain(x: usize, nS: i32, fs: f64, lin: usize, n: i32, fps: f64): void {
  const last = load<f64>(lin + (<usize>(n - 1) << 3));
  for (let s = 0; s < nS; s++) {
    const u = (<f64>s / fs) * fps;
    const kf = Math.floor(u);
    const k = <i32>kf;
    const lk = lin + (<usize>k << 3);
    const g = k + 1 < n ? load<f64>(lk) + (u - kf) * (load<f64>(lk, 8) - load<f64>(lk)) : last;
    const p = x + (<usize>s << 2);
    store<f32>(p, <f32>(<f64>load<f32>(p) * g));
  }
}

/** 1 when the last render met an argument it cannot reduce (see remPio2). */
export function failed(): i32 {
  return tooLarge ? 1 : 0;
}

/** The first byte after the kernel's static data: the host lays its arrays out from here. */
export function heapBase(): usize {
  return __heap_base;
}

/**
 * AssemblyScript source of the samplers' WebAssembly kernels (built by `npm run build:wasm` into
 * ../samplers-wasm.ts). Each kernel is a line-for-line port of a JS loop: coupled/ancestral.ts loop6Path
 * and chain-sampler.ts group6, with sfc32 (core/prng.ts Rng.next) and softmax-draw.ts softmaxDraw3
 * inlined. The same IEEE operations in the same order (WebAssembly never fuses or reorders floating
 * point), so a seed gives the JS loop's path bit for bit; WebAssembly reads its linear memory without
 * the typed arrays' bounds and type checks, which is where the time goes in JS.
 * All addresses are byte offsets into the module's memory; the host (../sampler-kernels.ts) lays out the
 * tables and copies states in and out.
 */

/** Math.exp of the host: the exact-weight fallback must use the same exp as the JS path. */
@external('env', 'exp')
declare function hostExp(x: f64): f64;

/** The draw's constants [K_PER_X, X_PER_K, EXP_FLOOR, MARGIN, 1/6, 1/24], then the EXP2 table. */
let constAt: usize = 0;
let exp2At: usize = 0;

export function setTables(constants: usize, exp2: usize): void {
  constAt = constants;
  exp2At = exp2;
}

/** softmax-draw.ts approxExp. */
@inline
function approxExp(x: f64): f64 {
  if (x < load<f64>(constAt, 16)) return 0;
  const k = <i32>Math.floor(x * load<f64>(constAt));
  const r = x - <f64>k * load<f64>(constAt, 8);
  const er = 1 + r * (1 + r * (0.5 + r * (load<f64>(constAt, 32) + r * load<f64>(constAt, 40))));
  return load<f64>(exp2At + (<usize>-k << 3)) * er;
}

/** softmaxDraw3's exact branch: categoricalIndex over the Math.exp weights. */
function exactDraw3(x0: f64, x1: f64, x2: f64, u: f64): i32 {
  const e0 = x0 == 0 ? 1.0 : hostExp(x0);
  const e1 = x1 == 0 ? 1.0 : hostExp(x1);
  const e2 = x2 == 0 ? 1.0 : hostExp(x2);
  let total = 0.0;
  total += e0;
  total += e1;
  total += e2;
  let r = u * total;
  r -= e0;
  if (r < 0) return 0;
  r -= e1;
  if (r < 0) return 1;
  r -= e2;
  if (r < 0) return 2;
  if (e2 > 0) return 2;
  if (e1 > 0) return 1;
  if (e0 > 0) return 0;
  return 2;
}

/** softmax-draw.ts softmaxDraw3. */
@inline
function draw3(v0: f64, v1: f64, v2: f64, u: f64): i32 {
  let mx = v0;
  if (v1 > mx) mx = v1;
  if (v2 > mx) mx = v2;
  const x0 = v0 - mx;
  const x1 = v1 - mx;
  const x2 = v2 - mx;
  const a0 = x0 == 0 ? 1.0 : approxExp(x0);
  const a1 = x1 == 0 ? 1.0 : approxExp(x1);
  const a2 = x2 == 0 ? 1.0 : approxExp(x2);
  const z = a0 + a1 + a2;
  const tol = load<f64>(constAt, 24) * z;
  const d0 = u * z - a0;
  if (d0 < -tol) return 0;
  if (d0 > tol) {
    const d1 = d0 - a1;
    if (d1 < -tol) return 1;
    if (d1 > tol && d1 - a2 < -tol) return 2;
  }
  return exactDraw3(x0, x1, x2, u);
}

/**
 * Bytes per row block: a row's weights in one place, [its first two edges' weights paired (12 doubles),
 * then its third edge's (6)], so a step reads one contiguous 144 bytes. Blocks are indexed by the row's
 * index r into I (the host passes R already offset by the first row's), so the block is R + r * 144.
 */
const ROW_BLOCK: usize = 144;

@inline
function i32At(base: usize, index: i32): i32 {
  return load<i32>(base + (<usize>index << 2));
}

@inline
function f64At(base: usize, index: i32): f64 {
  return load<f64>(base + (<usize>index << 3));
}

/**
 * coupled/ancestral.ts loop6Path: frames 1 .. T-1 of the coupled path. I is the sampler's packed int
 * table (S_0 in I[0..6)), except that the U tables' starts in I count from Uc (the coupling tables, kept
 * apart so that generators with the same coupling share one copy); R the row blocks (ROW_BLOCK); U2 the
 * coupling terms of each row's first two edges paired (per chain c and parent slot q: parent state s, own
 * state i at u2[c][q] + 2 (s N_c + i) doubles, u2 at U2meta), so that both logits are one f64x2 per step,
 * each lane the JS loop's additions in its order; phi rows at phi (`stride` doubles each, frame t of the
 * path at row t; hasPhi 0: bias only); rp the Rng's words; out receives chain c's frame t at
 * out + 4 (c T + t).
 */
export function coupled6(
  I: usize,
  Uc: usize,
  R: usize,
  U2: usize,
  U2meta: usize,
  tgtAt: i32,
  phi: usize,
  hasPhi: i32,
  stride: i32,
  T: i32,
  rp: usize,
  out: usize,
): void {
  // S_{t-1} in locals p0..p5 (each chain's parents are the other five, in ascending order), the Rng's
  // words in globals for the whole path, stored back at the end.
  let p0 = load<i32>(I);
  let p1 = load<i32>(I, 4);
  let p2 = load<i32>(I, 8);
  let p3 = load<i32>(I, 12);
  let p4 = load<i32>(I, 16);
  let p5 = load<i32>(I, 20);
  ra = load<i32>(rp);
  rb = load<i32>(rp, 4);
  rc = load<i32>(rp, 8);
  rd = load<i32>(rp, 12);
  for (let t: i32 = 1; t < T; t++) {
    const po: usize = phi + (<usize>(t * stride) << 3);
    let f1 = 0.0;
    let f2 = 0.0;
    let f3 = 0.0;
    let f4 = 0.0;
    let f5 = 0.0;
    if (hasPhi) {
      f1 = load<f64>(po, 8);
      f2 = load<f64>(po, 16);
      f3 = load<f64>(po, 24);
      f4 = load<f64>(po, 32);
      f5 = load<f64>(po, 40);
    }
    const o: usize = out + (<usize>t << 2);
    const T4: usize = <usize>T << 2;
    const n0 = coupledStep(0, p0, p1, p2, p3, p4, p5, I, Uc, R, U2, U2meta, tgtAt, hasPhi, f1, f2, f3, f4, f5);
    store<i32>(o, n0);
    const n1 = coupledStep(1, p1, p0, p2, p3, p4, p5, I, Uc, R, U2, U2meta, tgtAt, hasPhi, f1, f2, f3, f4, f5);
    store<i32>(o + T4, n1);
    const n2 = coupledStep(2, p2, p0, p1, p3, p4, p5, I, Uc, R, U2, U2meta, tgtAt, hasPhi, f1, f2, f3, f4, f5);
    store<i32>(o + 2 * T4, n2);
    const n3 = coupledStep(3, p3, p0, p1, p2, p4, p5, I, Uc, R, U2, U2meta, tgtAt, hasPhi, f1, f2, f3, f4, f5);
    store<i32>(o + 3 * T4, n3);
    const n4 = coupledStep(4, p4, p0, p1, p2, p3, p5, I, Uc, R, U2, U2meta, tgtAt, hasPhi, f1, f2, f3, f4, f5);
    store<i32>(o + 4 * T4, n4);
    const n5 = coupledStep(5, p5, p0, p1, p2, p3, p4, I, Uc, R, U2, U2meta, tgtAt, hasPhi, f1, f2, f3, f4, f5);
    store<i32>(o + 5 * T4, n5);
    p0 = n0;
    p1 = n1;
    p2 = n2;
    p3 = n3;
    p4 = n4;
    p5 = n5;
  }
  store<i32>(rp, ra);
  store<i32>(rp, rb, 4);
  store<i32>(rp, rc, 8);
  store<i32>(rp, rd, 12);
}

/** The Rng words (sfc32) of the path being drawn (coupled6's one Rng, or chains6's current chain's). */
let ra: i32 = 0;
let rb: i32 = 0;
let rc: i32 = 0;
let rd: i32 = 0;

/** Rng.next on the path's words: two sfc32 steps (nextU32), 53 bits. */
@inline
function pathUniform(): f64 {
  let st = ra + rb + rd;
  rd += 1;
  ra = rb ^ <i32>(<u32>rb >> 9);
  rb = rc + (rc << 3);
  rc = ((rc << 21) | <i32>(<u32>rc >> 11)) + st;
  const hi = <u32>st >> 5;
  st = ra + rb + rd;
  rd += 1;
  ra = rb ^ <i32>(<u32>rb >> 9);
  rb = rc + (rc << 3);
  rc = ((rc << 21) | <i32>(<u32>rc >> 11)) + st;
  const lo = <u32>st >> 6;
  return (<f64>hi * 67108864.0 + <f64>lo) / 9007199254740992.0;
}

/**
 * Chain c's draw at one frame of coupled6: i its state at t - 1, s0..s4 its parents' (the other chains in
 * ascending order). Inlined with a constant c, so each chain's step is written out.
 */
@inline
function coupledStep(
  c: i32,
  i: i32,
  s0: i32,
  s1: i32,
  s2: i32,
  s3: i32,
  s4: i32,
  I: usize,
  Uc: usize,
  R: usize,
  U2: usize,
  U2meta: usize,
  tgtAt: i32,
  hasPhi: i32,
  f1: f64,
  f2: f64,
  f3: f64,
  f4: f64,
  f5: f64,
): i32 {
  const m: usize = I + (<usize>(12 + 12 * c) << 2);
  const um: usize = U2meta + (<usize>(5 * c) << 2);
  const Nc = load<i32>(m);
  const r = load<i32>(m, 4) + i;
  const e0 = i32At(I, r);
  const wp: usize = R + <usize>r * ROW_BLOCK;
  let v01 = v128.load(wp);
  if (hasPhi) {
    v01 = f64x2.add(v01, f64x2.mul(v128.load(wp, 16), f64x2.splat(f1)));
    v01 = f64x2.add(v01, f64x2.mul(v128.load(wp, 32), f64x2.splat(f2)));
    v01 = f64x2.add(v01, f64x2.mul(v128.load(wp, 48), f64x2.splat(f3)));
    v01 = f64x2.add(v01, f64x2.mul(v128.load(wp, 64), f64x2.splat(f4)));
    v01 = f64x2.add(v01, f64x2.mul(v128.load(wp, 80), f64x2.splat(f5)));
  }
  v01 = f64x2.add(v01, v128.load(U2 + (<usize>(load<i32>(um) + 2 * (s0 * Nc + i)) << 3)));
  v01 = f64x2.add(v01, v128.load(U2 + (<usize>(load<i32>(um, 4) + 2 * (s1 * Nc + i)) << 3)));
  v01 = f64x2.add(v01, v128.load(U2 + (<usize>(load<i32>(um, 8) + 2 * (s2 * Nc + i)) << 3)));
  v01 = f64x2.add(v01, v128.load(U2 + (<usize>(load<i32>(um, 12) + 2 * (s3 * Nc + i)) << 3)));
  v01 = f64x2.add(v01, v128.load(U2 + (<usize>(load<i32>(um, 16) + 2 * (s4 * Nc + i)) << 3)));
  let v2: f64 = -Infinity;
  if (i32At(I, r + 1) - e0 == 3) {
    const j2 = i32At(I, tgtAt + e0 + 2);
    const wo: usize = wp + 96;
    v2 = load<f64>(wo);
    if (hasPhi) {
      v2 += load<f64>(wo, 8) * f1;
      v2 += load<f64>(wo, 16) * f2;
      v2 += load<f64>(wo, 24) * f3;
      v2 += load<f64>(wo, 32) * f4;
      v2 += load<f64>(wo, 40) * f5;
    }
    v2 += f64At(Uc, load<i32>(m, 28) + s0 * Nc + j2);
    v2 += f64At(Uc, load<i32>(m, 32) + s1 * Nc + j2);
    v2 += f64At(Uc, load<i32>(m, 36) + s2 * Nc + j2);
    v2 += f64At(Uc, load<i32>(m, 40) + s3 * Nc + j2);
    v2 += f64At(Uc, load<i32>(m, 44) + s4 * Nc + j2);
  }
  const k = draw3(f64x2.extract_lane(v01, 0), f64x2.extract_lane(v01, 1), v2, pathUniform());
  return i32At(I, tgtAt + e0 + k);
}

/**
 * chain-sampler.ts group6: C independent TPLHMM chains with 6 features, frames 1 .. T-1. I is the
 * group's packed table (states in I[0..C)), R its row blocks (ROW_BLOCK), so that both first logits are
 * one f64x2 per step; phi rows as in coupled6 (always present); rp holds C Rngs' words (16 bytes each);
 * out as in coupled6.
 */
export function chains6(
  C: i32,
  I: usize,
  R: usize,
  tgtAt: i32,
  phi: usize,
  stride: i32,
  T: i32,
  rp: usize,
  out: usize,
): void {
  // The chains are independent (each its own Rng), so each runs its whole path, its state in a local and
  // its Rng's words in the path globals.
  for (let c: i32 = 0; c < C; c++) {
    const rowAt = i32At(I, C + c);
    const r4: usize = rp + (<usize>c << 4);
    ra = load<i32>(r4);
    rb = load<i32>(r4, 4);
    rc = load<i32>(r4, 8);
    rd = load<i32>(r4, 12);
    let i = i32At(I, c);
    const o: usize = out + (<usize>(c * T) << 2);
    for (let t: i32 = 1; t < T; t++) {
      const po: usize = phi + (<usize>(t * stride) << 3);
      const f1 = load<f64>(po, 8);
      const f2 = load<f64>(po, 16);
      const f3 = load<f64>(po, 24);
      const f4 = load<f64>(po, 32);
      const f5 = load<f64>(po, 40);
      const r = rowAt + i;
      const e0 = i32At(I, r);
      // Lanes: edge e0 and e0 + 1, each v += w * f in the JS loop's order.
      const wp: usize = R + <usize>r * ROW_BLOCK;
      let v01 = v128.load(wp);
      v01 = f64x2.add(v01, f64x2.mul(v128.load(wp, 16), f64x2.splat(f1)));
      v01 = f64x2.add(v01, f64x2.mul(v128.load(wp, 32), f64x2.splat(f2)));
      v01 = f64x2.add(v01, f64x2.mul(v128.load(wp, 48), f64x2.splat(f3)));
      v01 = f64x2.add(v01, f64x2.mul(v128.load(wp, 64), f64x2.splat(f4)));
      v01 = f64x2.add(v01, f64x2.mul(v128.load(wp, 80), f64x2.splat(f5)));
      let v2: f64 = -Infinity;
      if (i32At(I, r + 1) - e0 == 3) {
        const wo: usize = wp + 96;
        v2 = load<f64>(wo);
        v2 += load<f64>(wo, 8) * f1;
        v2 += load<f64>(wo, 16) * f2;
        v2 += load<f64>(wo, 24) * f3;
        v2 += load<f64>(wo, 32) * f4;
        v2 += load<f64>(wo, 40) * f5;
      }
      const k = draw3(f64x2.extract_lane(v01, 0), f64x2.extract_lane(v01, 1), v2, pathUniform());
      i = i32At(I, tgtAt + e0 + k);
      store<i32>(o + (<usize>t << 2), i);
    }
    store<i32>(I + (<usize>c << 2), i);
    store<i32>(r4, ra);
    store<i32>(r4, rb, 4);
    store<i32>(r4, rc, 8);
    store<i32>(r4, rd, 12);
  }
}

/**
 * synthesis/smooth-curve.ts stateMeanCurve: run-centre knots of the n values at `values`, then the
 * monotone cubic Hermite through them (pchipInto) into `out`. Work: kx, ky, h, delta, m (n doubles each).
 */
export function smoothMeans(
  values: usize,
  n: i32,
  out: usize,
  kx: usize,
  ky: usize,
  h: usize,
  delta: usize,
  m: usize,
): void {
  if (n == 0) return;
  // runKnotsInto
  let K: i32 = 0;
  let a: i32 = 0;
  for (let t: i32 = 1; t <= n; t++) {
    if (t == n || f64At(values, t) != f64At(values, a)) {
      store<f64>(kx + (<usize>K << 3), <f64>(a + t - 1) / 2);
      store<f64>(ky + (<usize>K << 3), f64At(values, a));
      K++;
      a = t;
    }
  }
  // pchipInto (K >= 1 here)
  if (K == 1) {
    const y0 = load<f64>(ky);
    for (let t: i32 = 0; t < n; t++) store<f64>(out + (<usize>t << 3), y0);
  } else {
    for (let k: i32 = 0; k < K - 1; k++) {
      const hk = f64At(kx, k + 1) - f64At(kx, k);
      store<f64>(h + (<usize>k << 3), hk);
      store<f64>(delta + (<usize>k << 3), (f64At(ky, k + 1) - f64At(ky, k)) / hk);
    }
    for (let k: i32 = 1; k < K - 1; k++) {
      const dl = f64At(delta, k - 1);
      const dk = f64At(delta, k);
      if (dl * dk <= 0) store<f64>(m + (<usize>k << 3), 0);
      else {
        const hk = f64At(h, k);
        const hl = f64At(h, k - 1);
        const w1 = 2 * hk + hl;
        const w2 = hk + 2 * hl;
        store<f64>(m + (<usize>k << 3), (w1 + w2) / (w1 / dl + w2 / dk));
      }
    }
    store<f64>(m, 0);
    store<f64>(m + (<usize>(K - 1) << 3), 0);
    // The JS loops' conditions t <= x and t < xLast as integer bounds (knots are multiples of 1/2, so
    // floor and ceil are exact): the same frames get the same formula.
    const x0 = load<f64>(kx);
    const xLast = f64At(kx, K - 1);
    const below = <i32>Math.ceil(xLast);
    let t: i32 = 0;
    const y0 = load<f64>(ky);
    const head = min(n, <i32>Math.floor(x0) + 1);
    for (; t < head; t++) store<f64>(out + (<usize>t << 3), y0);
    const last = min(n, below);
    for (let k: i32 = 0; k < K - 1 && t < last; k++) {
      const xk = f64At(kx, k);
      const xk1 = f64At(kx, k + 1);
      const hk = f64At(h, k);
      const yk = f64At(ky, k);
      const yk1 = f64At(ky, k + 1);
      const mk = f64At(m, k);
      const mk1 = f64At(m, k + 1);
      const end = min(last, <i32>Math.floor(xk1) + 1);
      // Two frames per step in f64x2 lanes, each lane the scalar formula's operations in its order.
      if (t + 1 < end) {
        const XK = f64x2.splat(xk);
        const HK = f64x2.splat(hk);
        const A = f64x2.splat(yk);
        const B = f64x2.splat(mk);
        const C = f64x2.splat(yk1);
        const D = f64x2.splat(mk1);
        const one = f64x2.splat(1);
        const two = f64x2.splat(2);
        const three = f64x2.splat(3);
        const minusTwo = f64x2.splat(-2);
        for (; t + 1 < end; t += 2) {
          const tv = f64x2.replace_lane(f64x2.splat(<f64>t), 1, <f64>(t + 1));
          const s = f64x2.div(f64x2.sub(tv, XK), HK);
          const s2 = f64x2.mul(s, s);
          const s3 = f64x2.mul(s2, s);
          const a = f64x2.mul(f64x2.add(f64x2.sub(f64x2.mul(two, s3), f64x2.mul(three, s2)), one), A);
          const b = f64x2.mul(f64x2.mul(f64x2.add(f64x2.sub(s3, f64x2.mul(two, s2)), s), HK), B);
          const c = f64x2.mul(f64x2.add(f64x2.mul(minusTwo, s3), f64x2.mul(three, s2)), C);
          const d = f64x2.mul(f64x2.mul(f64x2.sub(s3, s2), HK), D);
          v128.store(out + (<usize>t << 3), f64x2.add(f64x2.add(f64x2.add(a, b), c), d));
        }
      }
      for (; t < end; t++) {
        const s = (<f64>t - xk) / hk;
        const s2 = s * s;
        const s3 = s2 * s;
        store<f64>(
          out + (<usize>t << 3),
          (2 * s3 - 3 * s2 + 1) * yk + (s3 - 2 * s2 + s) * hk * mk + (-2 * s3 + 3 * s2) * yk1 + (s3 - s2) * hk * mk1,
        );
      }
    }
    const yl = f64At(ky, K - 1);
    for (; t < n; t++) store<f64>(out + (<usize>t << 3), yl);
  }
}

/**
 * models/posture.ts butter4Pass over two interleaved signals (lane 0 the first, lane 1 the second), forward
 * then backward, in place: len frames of 16 bytes at x; c holds [b0, b1, a1, a2] of each section. Each
 * lane does the scalar loop's operations in its order, so the same bits.
 */
export function butter4Pair(x: usize, len: i32, c: usize): void {
  butter4Lanes(x, 0, 16, len, c);
  butter4Lanes(x, (<isize>len - 1) * 16, -16, len, c);
}

// b0 * u + b1 * u1 + b0 * u2 - a1 * y1 - a2 * y2 in both lanes, left to right as in JS.
@inline
function section(b0: v128, b1: v128, a1: v128, a2: v128, u: v128, u1: v128, u2: v128, y1: v128, y2: v128): v128 {
  return f64x2.sub(
    f64x2.sub(f64x2.add(f64x2.add(f64x2.mul(b0, u), f64x2.mul(b1, u1)), f64x2.mul(b0, u2)), f64x2.mul(a1, y1)),
    f64x2.mul(a2, y2),
  );
}

function butter4Lanes(x: usize, from: isize, step: isize, len: i32, c: usize): void {
  const p0 = f64x2.splat(load<f64>(c));
  const p1 = f64x2.splat(load<f64>(c, 8));
  const pa1 = f64x2.splat(load<f64>(c, 16));
  const pa2 = f64x2.splat(load<f64>(c, 24));
  const q0 = f64x2.splat(load<f64>(c, 32));
  const q1 = f64x2.splat(load<f64>(c, 40));
  const qa1 = f64x2.splat(load<f64>(c, 48));
  const qa2 = f64x2.splat(load<f64>(c, 56));
  const at0: usize = <usize>(<isize>x + from);
  const u = v128.load(at0);
  // Frame `from`: section one at its steady state, then section two at the steady state of its output.
  const ua = section(p0, p1, pa1, pa2, u, u, u, u, u);
  const z0 = section(q0, q1, qa1, qa2, ua, ua, ua, ua, ua);
  v128.store(at0, z0);
  let x1 = u;
  let x2 = u;
  let y1 = ua;
  let y2 = u;
  let w1 = ua;
  let w2 = ua;
  let z1 = z0;
  let z2 = ua;
  let at: isize = <isize>at0;
  for (let k: i32 = 1; k < len; k++) {
    at += step;
    const xi = v128.load(<usize>at);
    const y = section(p0, p1, pa1, pa2, xi, x1, x2, y1, y2);
    x2 = x1;
    x1 = xi;
    y2 = y1;
    y1 = y;
    const z = section(q0, q1, qa1, qa2, y, w1, w2, z1, z2);
    w2 = w1;
    w1 = y;
    z2 = z1;
    z1 = z;
    v128.store(<usize>at, z);
  }
}

/**
 * AssemblyScript source of the training kernels (built by `npm run build:wasm` into ../train-wasm.ts).
 * Each kernel is a line-for-line port of a JS loop of the training: coupled/switching-coupling.ts mStepU's
 * loopFive (the coupling M-step's objective and gradient) and coupled/gibbs-ffbs.ts conditionalChain +
 * forwardFilter (the coupling E-step's per-stream conditional HMM and its filter), forward-backward.ts
 * forwardBackwardScaled with switching-chains.ts lhmmTrans or tp-loop-hmm.ts softmaxRowsInto (the band
 * fits' E-step). The same IEEE operations in the same order
 * (WebAssembly never fuses or reorders floating point) and fdlibm's exp and log as V8 computes them, so
 * the results are the JS loop's bit for bit; WebAssembly reads its linear memory without the typed arrays'
 * bounds and type checks, which is where the time goes in JS. Addresses are byte offsets into the
 * module's memory, laid out by the host (../train-kernels.ts).
 */

/**
 * fdlibm's exp, operation for operation as core/portable-math.ts exp (V8's Math.exp up to V8 11, Node 20,
 * which runs the training): inlined here, since a call out to the host's Math.exp costs more than the
 * arithmetic (tests/models/train-kernels.test.ts checks it against Math.exp).
 */
function fdExp(xIn: f64): f64 {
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
function fdLog(xIn: f64): f64 {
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
export function exp(x: f64): f64 {
  return fdExp(x);
}

export function log(x: f64): f64 {
  return fdLog(x);
}

/** exp(d) for d = a - max(a): exp(0) is exactly 1, so the largest term needs no call. */
@inline
function expShifted(d: f64): f64 {
  return d == 0 ? 1.0 : fdExp(d);
}


@inline
function gathered(b: f64, x: usize, ix: usize): f64 {
  return (
    b +
    load<f64>(x + (<usize>load<i32>(ix) << 3)) +
    load<f64>(x + (<usize>load<i32>(ix, 4) << 3)) +
    load<f64>(x + (<usize>load<i32>(ix, 8) << 3)) +
    load<f64>(x + (<usize>load<i32>(ix, 12) << 3)) +
    load<f64>(x + (<usize>load<i32>(ix, 16) << 3))
  );
}

@inline
function scatter(g: f64, grad: usize, ix: usize): void {
  for (let q: usize = 0; q < 20; q += 4) {
    const p = grad + (<usize>load<i32>(ix + q) << 3);
    store<f64>(p, load<f64>(p) + g);
  }
}

/**
 * mStepU's loopFive: n examples of a chain with 5 parents and out-degrees 2 or 3 (base: 3 doubles per
 * example, ix: 15 ints, deg, chosen and same: 1 int), x the tables, grad the gradient (already holding the
 * ridge terms), v0 the ridge value. Returns the objective; adds the examples' gradient into grad. An
 * example with same[e] = d >= 0 is identical to the earlier example d (switching-coupling.ts collect), so
 * it takes d's log term and gradient weights from memo (4 doubles per example) instead of recomputing the
 * same numbers; the sums still run over every example in order.
 */
export function loopFive(
  n: i32,
  base: usize,
  ix: usize,
  deg: usize,
  chosen: usize,
  same: usize,
  memo: usize,
  x: usize,
  grad: usize,
  v0: f64,
): f64 {
  let v = v0;
  for (let e: i32 = 0; e < n; e++) {
    const o = ix + (<usize>(e * 15) << 2);
    const sd = load<i32>(same + (<usize>e << 2));
    let lt: f64;
    let g0: f64;
    let g1: f64;
    let g2: f64 = 0;
    if (sd >= 0) {
      const mp = memo + (<usize>sd << 5);
      lt = load<f64>(mp);
      g0 = load<f64>(mp, 8);
      g1 = load<f64>(mp, 16);
      g2 = load<f64>(mp, 24);
    } else {
      const bp = base + (<usize>(e * 3) << 3);
      const a0 = gathered(load<f64>(bp), x, o);
      const a1 = gathered(load<f64>(bp, 8), x, o + 20);
      const kc = load<i32>(chosen + (<usize>e << 2));
      if (load<i32>(deg + (<usize>e << 2)) == 3) {
        const a2 = gathered(load<f64>(bp, 16), x, o + 40);
        let mx = -Infinity;
        if (a0 > mx) mx = a0;
        if (a1 > mx) mx = a1;
        if (a2 > mx) mx = a2;
        const e0 = expShifted(a0 - mx);
        const e1 = expShifted(a1 - mx);
        const e2 = expShifted(a2 - mx);
        let z = 0.0;
        z += e0;
        z += e1;
        z += e2;
        lt = fdLog((kc == 0 ? e0 : kc == 1 ? e1 : e2) / z);
        g0 = e0 / z - (kc == 0 ? 1.0 : 0.0);
        g1 = e1 / z - (kc == 1 ? 1.0 : 0.0);
        g2 = e2 / z - (kc == 2 ? 1.0 : 0.0);
      } else {
        let mx = -Infinity;
        if (a0 > mx) mx = a0;
        if (a1 > mx) mx = a1;
        const e0 = expShifted(a0 - mx);
        const e1 = expShifted(a1 - mx);
        let z = 0.0;
        z += e0;
        z += e1;
        lt = fdLog((kc == 0 ? e0 : e1) / z);
        g0 = e0 / z - (kc == 0 ? 1.0 : 0.0);
        g1 = e1 / z - (kc == 1 ? 1.0 : 0.0);
      }
      const mp = memo + (<usize>e << 5);
      store<f64>(mp, lt);
      store<f64>(mp, g0, 8);
      store<f64>(mp, g1, 16);
      store<f64>(mp, g2, 24);
    }
    v -= lt;
    if (g0 != 0) scatter(g0, grad, o);
    if (g1 != 0) scatter(g1, grad, o + 20);
    if (g2 != 0) scatter(g2, grad, o + 40);
  }
  return v;
}

@inline
function i32At(base: usize, index: i32): i32 {
  return load<i32>(base + (<usize>index << 2));
}

@inline
function f64At(base: usize, index: i32): f64 {
  return load<f64>(base + (<usize>index << 3));
}

@inline
function setF64(base: usize, index: i32, v: f64): void {
  store<f64>(base + (<usize>index << 3), v);
}

@inline
function stateAt(base: usize, t: i32): i32 {
  return <i32>load<i16>(base + (<usize>t << 1));
}

/**
 * Layout of the E-step kernel's tables: at `chains`, per chain 8 ints [N, nnz, off, tgt, src, predOff,
 * predEdge, pi] (the last six addresses); at `eu`, C x C addresses of exp(U[c][d]) (0 on the diagonal);
 * at `seq`, per chain 3 addresses [eB, eW, states] (states as i16).
 */
const CH = 8;

/**
 * gibbs-ffbs.ts conditionalChain then forwardFilter for chain c of a sequence of T frames (coupled 0: every
 * U term dropped, the initial draw), into the work area's A, E, alpha and scale.
 */
export function conditionalFilter(
  C: i32,
  chains: usize,
  eu: usize,
  seq: usize,
  c: i32,
  T: i32,
  coupled: i32,
  A: usize,
  E: usize,
  alpha: usize,
  scale: usize,
  ebeta: usize,
  num: usize,
  den: usize,
  eR: usize,
  tk: usize,
): void {
  const cm = chains + (<usize>(c * CH) << 2);
  const N = load<i32>(cm);
  const nnz = load<i32>(cm, 4);
  const off: usize = load<i32>(cm, 8);
  const tgt: usize = load<i32>(cm, 12);
  const eB: usize = i32At(seq, 3 * c);
  const eW: usize = i32At(seq, 3 * c + 1);
  for (let t: i32 = 0; t < T; t++) {
    if (t > 0) {
      for (let j: i32 = 0; j < N; j++) setF64(ebeta, j, 1);
      if (coupled)
        for (let d: i32 = 0; d < C; d++) {
          if (d == c) continue;
          const tab: usize = i32At(eu, c * C + d);
          const b = stateAt(i32At(seq, 3 * d + 2), t - 1) * N;
          for (let j: i32 = 0; j < N; j++) setF64(ebeta, j, f64At(ebeta, j) * f64At(tab, b + j));
        }
      const rowT = t * nnz;
      for (let i: i32 = 0; i < N; i++) {
        let s = 0.0;
        const e1 = i32At(off, i + 1);
        for (let e = i32At(off, i); e < e1; e++) {
          const v = f64At(eW, rowT + e) * f64At(ebeta, i32At(tgt, e));
          setF64(A, rowT + e, v);
          s += v;
        }
        const inv = 1 / s;
        for (let e = i32At(off, i); e < e1; e++) setF64(A, rowT + e, f64At(A, rowT + e) * inv);
      }
    }
    const rowE = t * N;
    if (coupled && C > 1 && t + 1 < T) {
      for (let j: i32 = 0; j < N; j++) {
        setF64(num, j, 1);
        setF64(den, j, 1);
      }
      for (let d: i32 = 0; d < C; d++) {
        if (d == c) continue;
        const dm = chains + (<usize>(d * CH) << 2);
        const Nd = load<i32>(dm);
        const nnzD = load<i32>(dm, 4);
        const offD: usize = load<i32>(dm, 8);
        const tgtD: usize = load<i32>(dm, 12);
        const sd: usize = i32At(seq, 3 * d + 2);
        const eWd: usize = i32At(seq, 3 * d + 1);
        const id = stateAt(sd, t);
        const jd = stateAt(sd, t + 1);
        const e0 = i32At(offD, id);
        const deg = i32At(offD, id + 1) - e0;
        const rowD = (t + 1) * nnzD + e0;
        for (let k: i32 = 0; k < deg; k++) {
          setF64(eR, k, f64At(eWd, rowD + k));
          store<i32>(tk + (<usize>k << 2), i32At(tgtD, e0 + k));
        }
        for (let g: i32 = 0; g < C; g++) {
          if (g == d || g == c) continue;
          const tab: usize = i32At(eu, d * C + g);
          const b = stateAt(i32At(seq, 3 * g + 2), t) * Nd;
          for (let k: i32 = 0; k < deg; k++) setF64(eR, k, f64At(eR, k) * f64At(tab, b + i32At(tk, k)));
        }
        const euc: usize = i32At(eu, d * C + c);
        if (deg == 3) {
          const r0 = f64At(eR, 0);
          const r1 = f64At(eR, 1);
          const r2 = f64At(eR, 2);
          const t0 = i32At(tk, 0);
          const t1 = i32At(tk, 1);
          const t2 = i32At(tk, 2);
          for (let j: i32 = 0, b: i32 = 0; j < N; j++, b += Nd) {
            setF64(num, j, f64At(num, j) * f64At(euc, b + jd));
            setF64(
              den,
              j,
              f64At(den, j) * (r0 * f64At(euc, b + t0) + r1 * f64At(euc, b + t1) + r2 * f64At(euc, b + t2)),
            );
          }
        } else
          for (let j: i32 = 0; j < N; j++) {
            const b = j * Nd;
            let dsum = 0.0;
            for (let k: i32 = 0; k < deg; k++) dsum += f64At(eR, k) * f64At(euc, b + i32At(tk, k));
            setF64(num, j, f64At(num, j) * f64At(euc, b + jd));
            setF64(den, j, f64At(den, j) * dsum);
          }
      }
      let mx = 0.0;
      for (let j: i32 = 0; j < N; j++) {
        const v = (f64At(eB, rowE + j) * f64At(num, j)) / f64At(den, j);
        setF64(E, rowE + j, v);
        if (v > mx) mx = v;
      }
      const inv = mx > 0 ? 1 / mx : 1.0;
      for (let j: i32 = 0; j < N; j++) setF64(E, rowE + j, Math.max(f64At(E, rowE + j) * inv, 1e-300));
    } else for (let j: i32 = 0; j < N; j++) setF64(E, rowE + j, f64At(eB, rowE + j));
  }
  filter(cm, T, A, E, alpha, scale);
}

/** gibbs-ffbs.ts forwardFilter. */
@inline
function filter(cm: usize, T: i32, A: usize, E: usize, alpha: usize, scale: usize): void {
  const N = load<i32>(cm);
  const nnz = load<i32>(cm, 4);
  const src: usize = load<i32>(cm, 16);
  const predOff: usize = load<i32>(cm, 20);
  const predEdge: usize = load<i32>(cm, 24);
  const pi: usize = load<i32>(cm, 28);
  for (let t: i32 = 0; t < T; t++) {
    const row = t * N;
    let sum = 0.0;
    if (t == 0) {
      for (let j: i32 = 0; j < N; j++) {
        const a = f64At(pi, j) * f64At(E, j);
        setF64(alpha, j, a);
        sum += a;
      }
    } else {
      const prev = row - N;
      const rowA = t * nnz;
      let sumPrior = 0.0;
      for (let j: i32 = 0; j < N; j++) {
        let s = 0.0;
        const q1 = i32At(predOff, j + 1);
        for (let q = i32At(predOff, j); q < q1; q++) {
          const e = i32At(predEdge, q);
          s += f64At(alpha, prev + i32At(src, e)) * f64At(A, rowA + e);
        }
        sumPrior += s;
        const a = s * f64At(E, row + j);
        setF64(alpha, row + j, a);
        sum += a;
      }
      if (!(sum > 0) && sumPrior > 0) {
        for (let j: i32 = 0; j < N; j++) {
          let s = 0.0;
          const q1 = i32At(predOff, j + 1);
          for (let q = i32At(predOff, j); q < q1; q++) {
            const e = i32At(predEdge, q);
            s += f64At(alpha, prev + i32At(src, e)) * f64At(A, rowA + e);
          }
          setF64(alpha, row + j, s);
        }
        sum = sumPrior;
      }
    }
    if (!(sum > 0)) {
      for (let j: i32 = 0; j < N; j++) setF64(alpha, row + j, t == 0 ? f64At(pi, j) : 1 / <f64>N);
      sum = 1;
    }
    setF64(scale, t, sum);
    const inv = 1 / sum;
    for (let j: i32 = 0; j < N; j++) setF64(alpha, row + j, f64At(alpha, row + j) * inv);
  }
}

/** switching-chains.ts lhmmTrans: row t (nnz doubles) is group[t]'s row set. */
export function lhmmTrans(nnz: i32, rows: usize, group: usize, T: i32, out: usize): void {
  const bytes: usize = <usize>nnz << 3;
  for (let t: i32 = 0; t < T; t++) memory.copy(out + <usize>t * bytes, rows + <usize>i32At(group, t) * bytes, bytes);
}

/** tp-loop-hmm.ts softmaxRowsInto with the weights of frame t's group (Wf: nnz * D doubles per group). */
export function softmaxTrans(
  N: i32,
  nnz: i32,
  rowStart: usize,
  Wf: usize,
  D: i32,
  phi: usize,
  group: usize,
  T: i32,
  out: usize,
): void {
  for (let t: i32 = 0; t < T; t++) {
    const W: usize = Wf + (<usize>(i32At(group, t) * nnz * D) << 3);
    const po = t * D;
    const to = t * nnz;
    for (let i: i32 = 0; i < N; i++) {
      const e0 = i32At(rowStart, i);
      const e1 = i32At(rowStart, i + 1);
      let m = -Infinity;
      for (let e = e0; e < e1; e++) {
        let a = 0.0;
        for (let d: i32 = 0; d < D; d++) a += f64At(W, e * D + d) * f64At(phi, po + d);
        setF64(out, to + e, a);
        if (a > m) m = a;
      }
      let s = 0.0;
      for (let e = e0; e < e1; e++) {
        const v = expShifted(f64At(out, to + e) - m);
        setF64(out, to + e, v);
        s += v;
      }
      for (let e = e0; e < e1; e++) setF64(out, to + e, f64At(out, to + e) / s);
    }
  }
}

/**
 * forward-backward.ts forwardBackwardScaled with xiFrames (row t the moves t-1 -> t, row 0 zero) on
 * finite scaled emissions; topo at `tp`: 5 addresses [rowStart, source, target, predStart, predEdge].
 * Returns the log-likelihood (-Infinity: no path; gamma and xi are then not written).
 */
export function forwardBackward(
  N: i32,
  nnz: i32,
  tp: usize,
  pi: usize,
  emis: usize,
  logMax: usize,
  T: i32,
  trans: usize,
  alpha: usize,
  scale: usize,
  gamma: usize,
  xi: usize,
  beta: usize,
  nextBeta: usize,
  w: usize,
): f64 {
  const rowStart: usize = load<i32>(tp);
  const source: usize = load<i32>(tp, 4);
  const target: usize = load<i32>(tp, 8);
  const predStart: usize = load<i32>(tp, 12);
  const predEdge: usize = load<i32>(tp, 16);
  let logLik = 0.0;
  for (let t: i32 = 0; t < T; t++) {
    const row = t * N;
    if (t == 0) {
      for (let j: i32 = 0; j < N; j++) setF64(alpha, j, f64At(pi, j) * f64At(emis, j));
    } else {
      const prev = row - N;
      const tb = t * nnz;
      for (let j: i32 = 0; j < N; j++) {
        let a = 0.0;
        const q1 = i32At(predStart, j + 1);
        for (let q = i32At(predStart, j); q < q1; q++) {
          const e = i32At(predEdge, q);
          a += f64At(alpha, prev + i32At(source, e)) * f64At(trans, tb + e);
        }
        setF64(alpha, row + j, a * f64At(emis, row + j));
      }
    }
    let c = 0.0;
    for (let j: i32 = 0; j < N; j++) c += f64At(alpha, row + j);
    if (!(c > 0)) return -Infinity;
    setF64(scale, t, c);
    const inv = 1 / c;
    for (let j: i32 = 0; j < N; j++) setF64(alpha, row + j, f64At(alpha, row + j) * inv);
    logLik += fdLog(c) + f64At(logMax, t);
  }
  for (let j: i32 = 0; j < N; j++) setF64(beta, j, 1);
  for (let e: i32 = 0; e < nnz; e++) setF64(xi, e, 0);
  for (let t = T - 1; t >= 0; t--) {
    const row = t * N;
    let gs = 0.0;
    for (let j: i32 = 0; j < N; j++) {
      const g = f64At(alpha, row + j) * f64At(beta, j);
      setF64(gamma, row + j, g);
      gs += g;
    }
    const ig = 1 / gs;
    for (let j: i32 = 0; j < N; j++) setF64(gamma, row + j, f64At(gamma, row + j) * ig);
    if (t == 0) break;
    const prev = row - N;
    const tb = t * nnz;
    const ic = 1 / f64At(scale, t);
    for (let j: i32 = 0; j < N; j++) setF64(w, j, f64At(emis, row + j) * f64At(beta, j) * ic);
    for (let i: i32 = 0; i < N; i++) {
      let b = 0.0;
      const ai = f64At(alpha, prev + i);
      const e1 = i32At(rowStart, i + 1);
      for (let e = i32At(rowStart, i); e < e1; e++) {
        const v = f64At(trans, tb + e) * f64At(w, i32At(target, e));
        b += v;
        setF64(xi, tb + e, ai * v);
      }
      setF64(nextBeta, i, b);
    }
    memory.copy(beta, nextBeta, <usize>N << 3);
  }
  return logLik;
}

/**
 * softmax-regression.ts softmaxObjective's example sums (before the ridge terms): returns the value, adds
 * the gradient into grad (K*D) and, when acc != 0, the Hessian's packed pair x outer sums into acc
 * (K(K+1)/2 x D(D+1)/2). p (K), outer (D(D+1)/2) and cjk (K(K+1)/2) are scratch; each example's
 * probabilities go to probs (M x K), for softmaxHess at the same weights.
 */
export function softmaxSums(
  K: i32,
  D: i32,
  M: i32,
  features: usize,
  targets: usize,
  weights: usize,
  W: usize,
  grad: usize,
  acc: usize,
  p: usize,
  outer: usize,
  cjk: usize,
  probs: usize,
): f64 {
  const nPair = (K * (K + 1)) / 2;
  const nOuter = (D * (D + 1)) / 2;
  let value = 0.0;
  for (let m: i32 = 0; m < M; m++) {
    const wm = f64At(weights, m);
    if (!(wm > 0)) continue;
    const xo = m * D;
    const qo = m * K;
    let mx = -Infinity;
    for (let j: i32 = 0; j < K; j++) {
      let a = 0.0;
      for (let d: i32 = 0; d < D; d++) a += f64At(W, j * D + d) * f64At(features, xo + d);
      setF64(p, j, a);
      if (a > mx) mx = a;
    }
    let z = 0.0;
    for (let j: i32 = 0; j < K; j++) z += expShifted(f64At(p, j) - mx);
    const lse = mx + fdLog(z);
    let qs = 0.0;
    for (let j: i32 = 0; j < K; j++) {
      const q = f64At(targets, qo + j);
      qs += q;
      if (q != 0) value += wm * q * (f64At(p, j) - lse);
      setF64(p, j, fdExp(f64At(p, j) - lse));
    }
    for (let j: i32 = 0; j < K; j++) {
      const r = wm * (f64At(targets, qo + j) - qs * f64At(p, j));
      if (r != 0) for (let d: i32 = 0; d < D; d++) setF64(grad, j * D + d, f64At(grad, j * D + d) + r * f64At(features, xo + d));
    }
    for (let j: i32 = 0; j < K; j++) setF64(probs, qo + j, f64At(p, j));
    if (acc) {
      let o: i32 = 0;
      for (let d: i32 = 0; d < D; d++) {
        const xd = f64At(features, xo + d);
        for (let e = d; e < D; e++) setF64(outer, o++, xd * f64At(features, xo + e));
      }
      const wq = wm * qs;
      let q: i32 = 0;
      for (let j: i32 = 0; j < K; j++)
        for (let k = j; k < K; k++) setF64(cjk, q++, wq * f64At(p, j) * ((j == k ? 1.0 : 0.0) - f64At(p, k)));
      for (let pr: i32 = 0; pr < nPair; pr++) {
        const c = f64At(cjk, pr);
        if (c == 0) continue;
        const base = pr * nOuter;
        for (let o2: i32 = 0; o2 < nOuter; o2++) setF64(acc, base + o2, f64At(acc, base + o2) + c * f64At(outer, o2));
      }
    }
  }
  return value;
}

/** softmax-regression.ts softmaxValue's example sums (before the ridge terms). */
export function softmaxValueSum(K: i32, D: i32, M: i32, features: usize, targets: usize, weights: usize, W: usize, p: usize): f64 {
  let value = 0.0;
  for (let m: i32 = 0; m < M; m++) {
    const wm = f64At(weights, m);
    if (!(wm > 0)) continue;
    const xo = m * D;
    const qo = m * K;
    let mx = -Infinity;
    for (let j: i32 = 0; j < K; j++) {
      let a = 0.0;
      for (let d: i32 = 0; d < D; d++) a += f64At(W, j * D + d) * f64At(features, xo + d);
      setF64(p, j, a);
      if (a > mx) mx = a;
    }
    let z = 0.0;
    for (let j: i32 = 0; j < K; j++) z += expShifted(f64At(p, j) - mx);
    const lse = mx + fdLog(z);
    for (let j: i32 = 0; j < K; j++) {
      const q = f64At(targets, qo + j);
      if (q != 0) value += wm * q * (f64At(p, j) - lse);
    }
  }
  return value;
}

/**
 * softmaxSums's Hessian part alone from the probabilities it left in probs (the same weights, so the same
 * numbers without recomputing the softmax).
 */
export function softmaxHess(
  K: i32,
  D: i32,
  M: i32,
  features: usize,
  targets: usize,
  weights: usize,
  probs: usize,
  acc: usize,
  outer: usize,
  cjk: usize,
): void {
  const nPair = (K * (K + 1)) / 2;
  const nOuter = (D * (D + 1)) / 2;
  for (let m: i32 = 0; m < M; m++) {
    const wm = f64At(weights, m);
    if (!(wm > 0)) continue;
    const xo = m * D;
    const qo = m * K;
    let qs = 0.0;
    for (let j: i32 = 0; j < K; j++) qs += f64At(targets, qo + j);
    let o: i32 = 0;
    for (let d: i32 = 0; d < D; d++) {
      const xd = f64At(features, xo + d);
      for (let e = d; e < D; e++) setF64(outer, o++, xd * f64At(features, xo + e));
    }
    const wq = wm * qs;
    let q: i32 = 0;
    for (let j: i32 = 0; j < K; j++)
      for (let k = j; k < K; k++)
        setF64(cjk, q++, wq * f64At(probs, qo + j) * ((j == k ? 1.0 : 0.0) - f64At(probs, qo + k)));
    for (let pr: i32 = 0; pr < nPair; pr++) {
      const c = f64At(cjk, pr);
      if (c == 0) continue;
      const base = pr * nOuter;
      for (let o2: i32 = 0; o2 < nOuter; o2++) setF64(acc, base + o2, f64At(acc, base + o2) + c * f64At(outer, o2));
    }
  }
}

/**
 * switching-chains.ts eStepRows' sums of one sequence after its forward-backward: the gain statistics
 * (addGainStats: A, B, n per group) and each group's edge counts (counts: nnz doubles per group).
 */
export function lhmmStats(
  N: i32,
  nnz: i32,
  T: i32,
  group: usize,
  gamma: usize,
  xi: usize,
  y: usize,
  inv2: usize,
  means: usize,
  counts: usize,
  A: usize,
  B: usize,
  n: usize,
): void {
  for (let t: i32 = 0; t < T; t++) {
    const g = i32At(group, t);
    const yt = f64At(y, t);
    let a = 0.0;
    let b = 0.0;
    for (let i: i32 = 0; i < N; i++) {
      const w = f64At(gamma, t * N + i) * f64At(inv2, i);
      a += w;
      b += w * f64At(means, i);
    }
    setF64(A, g, f64At(A, g) + a * yt * yt);
    setF64(B, g, f64At(B, g) + b * yt);
    setF64(n, g, f64At(n, g) + 1);
  }
  for (let t: i32 = 1; t < T; t++) {
    const c: usize = counts + (<usize>(i32At(group, t) * nnz) << 3);
    const o = t * nnz;
    for (let e: i32 = 0; e < nnz; e++) setF64(c, e, f64At(c, e) + f64At(xi, o + e));
  }
}

/**
 * switching-chains.ts groupEmissions for one sequence: frame t's scaled emissions from the Gaussians of its
 * group (mu, inv = 1/sd, logSd = log sd + log sqrt(2 pi): N per group) into emis (T x N) and logMax (T),
 * lb (N) scratch. Returns 0 when some frame has no finite log-emission (the JS `finite` false).
 */
export function groupEmissions(
  N: i32,
  mu: usize,
  inv: usize,
  logSd: usize,
  y: usize,
  group: usize,
  T: i32,
  lb: usize,
  emis: usize,
  logMax: usize,
): i32 {
  let finite: i32 = 1;
  for (let t: i32 = 0; t < T; t++) {
    const o = i32At(group, t) * N;
    const yt = f64At(y, t);
    let m = -Infinity;
    for (let j: i32 = 0; j < N; j++) {
      const z = (yt - f64At(mu, o + j)) * f64At(inv, o + j);
      const v = -0.5 * z * z - f64At(logSd, o + j);
      setF64(lb, j, v);
      if (v > m) m = v;
    }
    if (!isFinite<f64>(m)) {
      finite = 0;
      m = 0;
    }
    setF64(logMax, t, m);
    const row = t * N;
    for (let j: i32 = 0; j < N; j++) setF64(emis, row + j, Math.max(expShifted(f64At(lb, j) - m), 1e-300));
  }
  return finite;
}

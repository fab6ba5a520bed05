/**
 * The coupling's kernels: coupled/switching-coupling.ts mStepU's loopFive (the M-step's objective and
 * gradient) and coupled/gibbs-ffbs.ts conditionalChain + forwardFilter (the E-step's per-stream
 * conditional HMM and its filter).
 */
import { f64At, i32At, setF64, stateAt } from './access';
import { expShifted, fdLog } from '../../../core/wasm/assembly/fdlibm';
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

/**
 * AssemblyScript source of the duration-aware Viterbi's WebAssembly kernel (built into
 * ../viterbi-wasm.ts): the forward recursion of duration-viterbi.ts, line for line. The same f64
 * operations in the same order (WebAssembly never fuses or reorders floating point), so it gives the JS
 * loop's scores, durations and back-pointers bit for bit; linear memory has no bounds or type checks.
 * Addresses are byte offsets set by the host (../../duration-viterbi.ts).
 *
 * Layout (A active classes, T1 = T + 1): cum, entry (f64) and entryFrom (i32) class-major, a * T1 + t;
 * delta (f64), backD and backPrev (i32) time-major, t * A + a; duration scores of class a at
 * wDur + 8 * (wOff[a] + d); transition scores wTrans[ai * A + aj]; backPrev and entryFrom hold active
 * class indices (-1: none).
 */

export function forward(
  A: i32,
  T: i32,
  cum: usize,
  entry: usize,
  entryFrom: usize,
  delta: usize,
  backD: usize,
  backPrev: usize,
  wDur: usize,
  wOff: usize,
  dMin: usize,
  dMax: usize,
  wTrans: usize,
): void {
  const T1 = T + 1;
  const NEG = -Infinity;
  for (let t = 1; t <= T; t++) {
    for (let a = 0; a < A; a++) {
      const base = a * T1;
      const w = wDur + (<usize>load<i32>(wOff + (<usize>a << 2)) << 3);
      const hi = load<i32>(dMax + (<usize>a << 2));
      const dHi = hi < t ? hi : t;
      let best = NEG;
      let bestD = 0;
      const ct = load<f64>(cum + (<usize>(base + t) << 3));
      for (let d = load<i32>(dMin + (<usize>a << 2)); d <= dHi; d++) {
        const s = <usize>(base + t - d) << 3;
        const v = load<f64>(entry + s) + ct - load<f64>(cum + s) + load<f64>(w + (<usize>d << 3));
        if (v > best) {
          best = v;
          bestD = d;
        }
      }
      const o = <usize>(t * A + a);
      store<f64>(delta + (o << 3), best);
      store<i32>(backD + (o << 2), bestD);
      store<i32>(
        backPrev + (o << 2),
        best != NEG ? load<i32>(entryFrom + (<usize>(base + t - bestD) << 2)) : -1,
      );
    }
    if (t < T) {
      for (let aj = 0; aj < A; aj++) {
        let best = NEG;
        let from = -1;
        for (let ai = 0; ai < A; ai++) {
          const di = load<f64>(delta + (<usize>(t * A + ai) << 3));
          if (di == NEG) continue;
          const v = di + load<f64>(wTrans + (<usize>(ai * A + aj) << 3));
          if (v > best) {
            best = v;
            from = ai;
          }
        }
        store<f64>(entry + (<usize>(aj * T1 + t) << 3), best);
        store<i32>(entryFrom + (<usize>(aj * T1 + t) << 2), from);
      }
    }
  }
}

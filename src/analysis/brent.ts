/**
 * Brent's minimisation without derivatives (R. P. Brent, "Algorithms for Minimization without
 * Derivatives", 1973, ch. 5), in the formulation of the public netlib C routine fminbr
 * (O. Keselyov, 1991), the one Praat's pitch refinement follows: a golden-section step towards the
 * larger part of [a, b], replaced by the parabola through x, w, v when that falls inside the bracket
 * (at least 2 tol_act from its ends) and is shorter than the golden step; every step is at least
 * tol_act = sqrt(eps) |x| + tol / 3, and the search stops when [a, b] lies within 2 tol_act of x.
 * The tolerance is relative to |x|, so callers must pass the coordinates Praat uses (algorithms.md 6.1).
 */
export interface BrentResult {
  x: number;
  fx: number;
  evaluations: number;
}

const GOLDEN = 1 - (Math.sqrt(5) - 1) / 2;
const SQRT_EPS = Math.sqrt(2 ** -53);

export function minimizeBrent(
  f: (x: number) => number,
  a: number,
  b: number,
  tol: number,
  maxIter = 60,
): BrentResult {
  let v = a + GOLDEN * (b - a);
  let fv = f(v);
  let x = v;
  let w = v;
  let fx = fv;
  let fw = fv;
  let evaluations = 1;
  for (let iter = 0; iter < maxIter; iter++) {
    const range = b - a;
    const mid = 0.5 * (a + b);
    const tolAct = SQRT_EPS * Math.abs(x) + tol / 3;
    if (Math.abs(x - mid) + range / 2 <= 2 * tolAct) break;
    let step = GOLDEN * (x < mid ? b - x : a - x);
    if (Math.abs(x - w) >= tolAct) {
      // Parabola through (v, fv), (w, fw), (x, fx); its step is p / q.
      const t = (x - w) * (fx - fv);
      let q = (x - v) * (fx - fw);
      let p = (x - v) * q - (x - w) * t;
      q = 2 * (q - t);
      if (q > 0) p = -p;
      else q = -q;
      if (Math.abs(p) < Math.abs(step * q) && p > q * (a - x + 2 * tolAct) && p < q * (b - x - 2 * tolAct))
        step = p / q;
    }
    if (Math.abs(step) < tolAct) step = step > 0 ? tolAct : -tolAct;
    const u = x + step;
    const fu = f(u);
    evaluations++;
    if (fu <= fx) {
      if (u < x) b = x;
      else a = x;
      v = w;
      w = x;
      x = u;
      fv = fw;
      fw = fx;
      fx = fu;
    } else {
      if (u < x) a = u;
      else b = u;
      if (fu <= fw || w === x) {
        v = w;
        w = u;
        fv = fw;
        fw = fu;
      } else if (fu <= fv || v === x || v === w) {
        v = u;
        fv = fu;
      }
    }
  }
  return { x, fx, evaluations };
}

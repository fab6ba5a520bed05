/**
 * Windowed-sinc interpolation of a sampled sequence, as Praat's pitch analysis uses it
 * (algorithms.md 6.1 step 5): y at real position x (0-based) from the 2D neighbours
 * i in [midleft + 1 - D, midleft + D], each weighted by sinc(pi (x - i)) times a raised-cosine window
 * 0.5 (1 + cos(pi (x - i) / L)), with L = x - left + 1 on the left side and right - x + 1 on the right.
 * D is clipped so that the neighbours stay inside the array; outside the array the edge value is
 * returned, and y[x] exactly at integers.
 *
 * The sines and cosines are advanced by recurrences (sin(a + pi) = -sin(a); the window's cosines by
 * Chebyshev's), so a call costs about 16 D flops, D divisions and one Math.sin.
 */
export function interpolateSinc(y: Float64Array, n: number, x: number, maxDepth: number): number {
  if (n < 1) return Number.NaN;
  if (x > n - 1) return y[n - 1];
  if (x < 0) return y[0];
  const midleft = Math.floor(x);
  if (x === midleft) return y[midleft];
  const midright = midleft + 1;
  let depth = maxDepth;
  if (depth > midright) depth = midright;
  if (depth > n - 1 - midleft) depth = n - 1 - midleft;
  if (depth <= 0) return y[Math.floor(x + 0.5)];
  if (depth === 1) return y[midleft] + (x - midleft) * (y[midright] - y[midleft]);
  const left = midright - depth;
  const right = midleft + depth;

  // Term t of the left side is i = midleft - t, phase aL = pi (x - i); of the right side
  // i = midright + t, phase aR = pi (i - x). Both sides have `depth` terms and are summed in one
  // loop, with one division per pair of terms (1 / aL = aR / (aL aR)).
  let aL = Math.PI * (x - midleft);
  let aR = Math.PI * (midright - x);
  // sin(aR) = sin(pi - aL) = sin(aL), and both change sign at every step.
  let h = 0.5 * Math.sin(aL);
  const dL = Math.PI / (x - left + 1);
  const dR = Math.PI / (right - x + 1);
  const tL = (x - midleft) * dL;
  const tR = (midright - x) * dR;
  // Window cosines by the Chebyshev recurrence c_{t+1} = 2 cos(d) c_t - c_{t-1}, started from
  // c_0 = cos(t0) and c_{-1} = cos(t0 - d).
  const cdL = cosSmall(dL);
  const cdR = cosSmall(dR);
  const kL = 2 * cdL;
  const kR = 2 * cdR;
  let cL = cosSmall(tL);
  let cR = cosSmall(tR);
  let pL = cL * cdL + sinSmall(tL) * sinSmall(dL);
  let pR = cR * cdR + sinSmall(tR) * sinSmall(dR);
  let result = 0;
  for (let t = 0; t < depth; t++) {
    result += (h / (aL * aR)) * (y[midleft - t] * aR * (1 + cL) + y[midright + t] * aL * (1 + cR));
    aL += Math.PI;
    aR += Math.PI;
    h = -h;
    const nL = kL * cL - pL;
    pL = cL;
    cL = nL;
    const nR = kR * cR - pR;
    pR = cR;
    cR = nR;
  }
  return result;
}

// Sine and cosine of the window's angles, all in [0, pi / depth): Taylor polynomials (the
// first omitted term is below 1e-20 for |a| <= 0.25, so they are as exact as Math.sin/cos), and
// Math.sin/cos for larger angles (depth < 13, near the array's edges).
const S3 = -1 / 6;
const S5 = 1 / 120;
const S7 = -1 / 5040;
const S9 = 1 / 362880;
const S11 = -1 / 39916800;
const S13 = 1 / 6227020800;
const C2 = -1 / 2;
const C4 = 1 / 24;
const C6 = -1 / 720;
const C8 = 1 / 40320;
const C10 = -1 / 3628800;
const C12 = 1 / 479001600;
const C14 = -1 / 87178291200;

function sinSmall(a: number): number {
  if (a > 0.25 || a < -0.25) return Math.sin(a);
  const u = a * a;
  return a + a * u * (S3 + u * (S5 + u * (S7 + u * (S9 + u * (S11 + u * S13)))));
}

function cosSmall(a: number): number {
  if (a > 0.25 || a < -0.25) return Math.cos(a);
  const u = a * a;
  return 1 + u * (C2 + u * (C4 + u * (C6 + u * (C8 + u * (C10 + u * (C12 + u * C14))))));
}

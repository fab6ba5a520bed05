/**
 * Windowed-sinc interpolation of a sampled sequence, as Praat's pitch analysis uses it
 * (algorithms.md 6.1 step 5): y at real position x (0-based) from the 2D neighbours
 * i in [midleft + 1 - D, midleft + D], each weighted by sinc(pi (x - i)) times a raised-cosine window
 * 0.5 (1 + cos(pi (x - i) / L)), with L = x - left + 1 on the left side and right - x + 1 on the right.
 * D is clipped so that the neighbours stay inside the array; outside the array the edge value is
 * returned, and y[x] exactly at integers.
 *
 * The sines and cosines are advanced by angle-addition recurrences (sin(a + pi) = -sin(a), and a
 * rotation by pi / L per step), so a call costs 2D multiply-adds and four trigonometric calls.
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
  let result = 0;

  // Left side: i = midleft, midleft - 1, ..., left; phase a = pi (x - i).
  let a = Math.PI * (x - midleft);
  let halfSin = 0.5 * Math.sin(a);
  let L = x - left + 1;
  let ca = Math.cos(a / L);
  let sa = Math.sin(a / L);
  let cd = Math.cos(Math.PI / L);
  let sd = Math.sin(Math.PI / L);
  for (let i = midleft; i >= left; i--) {
    result += y[i] * ((halfSin / a) * (1 + ca));
    a += Math.PI;
    const c = ca * cd - sa * sd;
    sa = ca * sd + sa * cd;
    ca = c;
    halfSin = -halfSin;
  }

  // Right side: i = midright, ..., right; phase a = pi (i - x).
  a = Math.PI * (midright - x);
  halfSin = 0.5 * Math.sin(a);
  L = right - x + 1;
  ca = Math.cos(a / L);
  sa = Math.sin(a / L);
  cd = Math.cos(Math.PI / L);
  sd = Math.sin(Math.PI / L);
  for (let i = midright; i <= right; i++) {
    result += y[i] * ((halfSin / a) * (1 + ca));
    a += Math.PI;
    const c = ca * cd - sa * sd;
    sa = ca * sd + sa * cd;
    ca = c;
    halfSin = -halfSin;
  }
  return result;
}

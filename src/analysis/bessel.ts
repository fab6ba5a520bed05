import { exp } from '../core/portable-math.ts';

/**
 * Modified Bessel function of the first kind, order 0, by its power series
 * I0(x) = sum_k ((x/2)^2k / (k!)^2), summed until the terms stop changing the sum. All terms are
 * positive, so the series is accurate to a few ulps for the arguments the Kaiser window of
 * Praat's intensity needs (0 <= x <= 2 pi^2 + 0.5, algorithms.md 6.2); for |x| > 700 it overflows.
 */
export function besselI0(x: number): number {
  const q = (x * x) / 4;
  let term = 1;
  let sum = 1;
  for (let k = 1; k < 1000; k++) {
    term *= q / (k * k);
    const next = sum + term;
    if (next === sum) break;
    sum = next;
  }
  return sum;
}

/**
 * I0 by the polynomial approximations of Abramowitz & Stegun 9.8.1 (|x| < 3.75, error < 1.6e-7) and
 * 9.8.2 (x >= 3.75, error of the polynomial factor < 1.9e-7). Praat's Kaiser window uses these, so
 * the intensity weights take them to agree with Praat beyond the 1e-7 level.
 */
export function besselI0AS(x: number): number {
  const ax = Math.abs(x);
  if (ax < 3.75) {
    let t = ax / 3.75;
    t *= t;
    return (
      1 +
      t * (3.5156229 + t * (3.0899424 + t * (1.2067492 + t * (0.2659732 + t * (0.0360768 + t * 0.0045813)))))
    );
  }
  const t = 3.75 / ax;
  return (
    (exp(ax) / Math.sqrt(ax)) *
    (0.39894228 +
      t *
        (0.01328592 +
          t *
            (0.00225319 +
              t *
                (-0.00157565 +
                  t *
                    (0.00916281 +
                      t * (-0.02057706 + t * (0.02635537 + t * (-0.01647633 + t * 0.00392377))))))))
  );
}

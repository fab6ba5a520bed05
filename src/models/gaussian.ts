/** Scalar Gaussian densities and the paper's hand-set "interval" Gaussians (section 3, Fig. 1). */

const LOG_SQRT_2PI = 0.5 * Math.log(2 * Math.PI);

export function logNormalPdf(x: number, mean: number, sd: number): number {
  const z = (x - mean) / sd;
  return -0.5 * z * z - Math.log(sd) - LOG_SQRT_2PI;
}

/**
 * N Gaussians partitioning [lo, hi] into N equal intervals: mean = interval centre, sd = `sdFactor`
 * times the interval width (paper: "its variance is defined according to the width of this interval").
 * sdFactor 0.5 makes neighbouring densities cross at half their peak height, so the whole range is covered.
 */
export function intervalGaussians(
  lo: number,
  hi: number,
  n: number,
  sdFactor = 0.5,
): { means: number[]; sds: number[] } {
  if (!(hi > lo)) hi = lo + 1e-3;
  const width = (hi - lo) / n;
  const means = Array.from({ length: n }, (_, k) => lo + (k + 0.5) * width);
  const sds = Array.from({ length: n }, () => sdFactor * width);
  return { means, sds };
}

/** Log-emission matrix logB[t*N + j] = log N(y_t; means[j], sds[j]^2). */
export function gaussianLogEmissions(
  y: ArrayLike<number>,
  means: ArrayLike<number>,
  sds: ArrayLike<number>,
): Float64Array {
  const T = y.length;
  const N = means.length;
  const out = new Float64Array(T * N);
  const logSd = new Float64Array(N);
  const inv = new Float64Array(N);
  for (let j = 0; j < N; j++) {
    logSd[j] = Math.log(sds[j]) + LOG_SQRT_2PI;
    inv[j] = 1 / sds[j];
  }
  for (let t = 0; t < T; t++) {
    const yt = y[t];
    const row = t * N;
    for (let j = 0; j < N; j++) {
      const z = (yt - means[j]) * inv[j];
      out[row + j] = -0.5 * z * z - logSd[j];
    }
  }
  return out;
}

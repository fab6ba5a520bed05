import { RealFft } from './fft.ts';

/**
 * DCT-I of y[0..n] (n a RealFft size): Y_j = (y_0 + (-1)^j y_n) / 2 + sum_{k=1}^{n-1} y_k cos(pi j k / n),
 * j = 0..n, by one real FFT of length n (Numerical Recipes' cosft1 construction: fold y into
 * z_k = (y_k + y_{n-k}) / 2 - sin(pi k / n) (y_k - y_{n-k}); the even outputs are Re Z, the odd ones a
 * running sum of -Im Z). The inverse DFT of a real, even spectrum of length 2n is Y / n, so this gives
 * an autocorrelation from a power spectrum at half the cost of a full inverse.
 */
export class CosineTransform {
  readonly n: number;
  private readonly fft: RealFft;
  private readonly sn: Float64Array;
  private readonly cs: Float64Array;
  private readonly z: Float64Array;
  private readonly re: Float64Array;
  private readonly im: Float64Array;

  constructor(n: number) {
    this.fft = new RealFft(n);
    this.n = n;
    this.sn = new Float64Array(n / 2);
    this.cs = new Float64Array(n / 2);
    for (let k = 0; k < n / 2; k++) {
      this.sn[k] = Math.sin((Math.PI * k) / n);
      this.cs[k] = Math.cos((Math.PI * k) / n);
    }
    this.z = new Float64Array(n);
    this.re = new Float64Array(n / 2 + 1);
    this.im = new Float64Array(n / 2 + 1);
  }

  /** y has n + 1 values; out receives Y_0..Y_limit (limit <= n). */
  transform(y: Float64Array, out: Float64Array, limit = this.n): void {
    const { n, z, sn, cs, re, im } = this;
    const h = n >> 1;
    z[0] = 0.5 * (y[0] + y[n]);
    let sum = 0.5 * (y[0] - y[n]);
    for (let k = 1; k < h; k++) {
      const a = y[k];
      const b = y[n - k];
      const mean = 0.5 * (a + b);
      const diff = a - b;
      z[k] = mean - sn[k] * diff;
      z[n - k] = mean + sn[k] * diff;
      sum += cs[k] * diff;
    }
    z[h] = y[h];
    this.fft.forwardUpTo(z, re, im, limit >> 1);
    // Y_{2m} = Re Z_m; Y_1 = sum; Y_{2m+1} = Y_{2m-1} - Im Z_m.
    out[0] = re[0];
    for (let j = 1; j <= limit; j += 2) {
      if (j > 1) sum -= im[(j - 1) >> 1];
      out[j] = sum;
      if (j + 1 <= limit) out[j + 1] = re[(j + 1) >> 1];
    }
  }
}

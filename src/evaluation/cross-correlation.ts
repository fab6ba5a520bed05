/**
 * Lagged normalised cross-correlation r(lag) = mean over the overlap of z_x(t) z_y(t + lag), with
 * each signal z-scored within its episode, pooled over episodes (sums of products and counts).
 * A positive lag means y follows x. A constant signal has no z-score: that episode adds nothing and
 * the pooled value stays 0 (the still baseline then correlates with nothing).
 */
export class LaggedCorrelation {
  readonly maxLag: number;
  private sum: Float64Array;
  private count: Float64Array;

  constructor(maxLag: number) {
    this.maxLag = maxLag;
    this.sum = new Float64Array(2 * maxLag + 1);
    this.count = new Float64Array(2 * maxLag + 1);
  }

  add(x: ArrayLike<number>, y: ArrayLike<number>): void {
    const n = Math.min(x.length, y.length);
    const zx = zscore(x, n);
    const zy = zscore(y, n);
    for (let lag = -this.maxLag; lag <= this.maxLag; lag++) {
      const lo = Math.max(0, -lag);
      const hi = Math.min(n, n - lag);
      if (hi <= lo) continue;
      let s = 0;
      if (zx && zy) for (let t = lo; t < hi; t++) s += zx[t] * zy[t + lag];
      this.sum[lag + this.maxLag] += s;
      this.count[lag + this.maxLag] += hi - lo;
    }
  }

  /** r at lags -maxLag..maxLag. */
  result(): Float64Array {
    return this.sum.map((s, i) => (this.count[i] > 0 ? s / this.count[i] : 0));
  }
}

function zscore(x: ArrayLike<number>, n: number): Float64Array | null {
  let m = 0;
  for (let i = 0; i < n; i++) m += x[i];
  m /= n;
  let v = 0;
  for (let i = 0; i < n; i++) v += (x[i] - m) * (x[i] - m);
  const sd = Math.sqrt(v / n);
  if (!(sd > 1e-12)) return null;
  const z = new Float64Array(n);
  for (let i = 0; i < n; i++) z[i] = (x[i] - m) / sd;
  return z;
}

export interface CorrelationPeak {
  /** Lag (s) of the largest |r|, and r there. */
  lagSeconds: number;
  r: number;
}

export function peakOf(r: ArrayLike<number>, maxLag: number, fps: number): CorrelationPeak {
  let best = 0;
  for (let i = 1; i < r.length; i++) if (Math.abs(r[i]) > Math.abs(r[best])) best = i;
  return { lagSeconds: (best - maxLag) / fps, r: r[best] };
}

/** RMS difference between two correlation curves (how far a synthetic one is from the real). */
export function curveRmsDifference(a: ArrayLike<number>, b: ArrayLike<number>): number {
  let s = 0;
  for (let i = 0; i < a.length; i++) s += (a[i] - b[i]) ** 2;
  return Math.sqrt(s / a.length);
}

/**
 * Welch power spectral density (Hann window, 50% overlap, constant detrend, one-sided density as
 * scipy.signal.welch's defaults) and the log-spectral distance between two PSDs.
 */

/** In-place iterative radix-2 complex FFT; re.length must be a power of two. */
function fftInPlace(re: Float64Array, im: Float64Array): void {
  const n = re.length;
  for (let i = 1, j = 0; i < n; i++) {
    let bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) {
      [re[i], re[j]] = [re[j], re[i]];
      [im[i], im[j]] = [im[j], im[i]];
    }
  }
  for (let len = 2; len <= n; len <<= 1) {
    const ang = (-2 * Math.PI) / len;
    const wr = Math.cos(ang);
    const wi = Math.sin(ang);
    for (let i = 0; i < n; i += len) {
      let cr = 1;
      let ci = 0;
      for (let k = 0; k < len / 2; k++) {
        const ar = re[i + k + len / 2] * cr - im[i + k + len / 2] * ci;
        const ai = re[i + k + len / 2] * ci + im[i + k + len / 2] * cr;
        re[i + k + len / 2] = re[i + k] - ar;
        im[i + k + len / 2] = im[i + k] - ai;
        re[i + k] += ar;
        im[i + k] += ai;
        const t = cr * wr - ci * wi;
        ci = cr * wi + ci * wr;
        cr = t;
      }
    }
  }
}

export interface Psd {
  /** Bin frequencies (Hz), 0..fs/2 in steps fs/nfft. */
  freqs: Float64Array;
  /** Density in units^2/Hz. */
  power: Float64Array;
  /** Number of averaged segments (0 when the signal was empty). */
  segments: number;
}

export interface WelchOptions {
  fs: number;
  /** Segment length (default 256); a shorter signal is one segment of its own length. */
  nperseg?: number;
  /** FFT length, a power of two >= nperseg (default: nperseg rounded up). */
  nfft?: number;
}

function nextPow2(n: number): number {
  let p = 1;
  while (p < n) p <<= 1;
  return p;
}

/** Periodic Hann window of length n (scipy's get_window('hann', n), fftbins=True). */
export function hann(n: number): Float64Array {
  const w = new Float64Array(n);
  for (let i = 0; i < n; i++) w[i] = 0.5 - 0.5 * Math.cos((2 * Math.PI * i) / n);
  return w;
}

/**
 * Welch PSD as scipy.signal.welch(x, fs, window='hann', nperseg, noverlap=nperseg//2, nfft,
 * detrend='constant', scaling='density'). Returns the segment sums un-averaged through `accumulate`.
 */
export function welchPsd(x: ArrayLike<number>, opts: WelchOptions): Psd {
  const acc = new WelchAccumulator(opts);
  acc.add(x);
  return acc.result();
}

/** Averages Welch segments over several signals (episodes) on one frequency grid. */
export class WelchAccumulator {
  readonly nperseg: number;
  readonly nfft: number;
  readonly fs: number;
  private sum: Float64Array;
  private count = 0;

  constructor(opts: WelchOptions) {
    this.fs = opts.fs;
    this.nperseg = opts.nperseg ?? 256;
    this.nfft = opts.nfft ?? nextPow2(this.nperseg);
    this.sum = new Float64Array(this.nfft / 2 + 1);
  }

  /** Adds every segment of x; a signal shorter than nperseg is one zero-padded segment with its own window. */
  add(x: ArrayLike<number>): void {
    const n = x.length;
    if (n < 8) return;
    const seg = Math.min(this.nperseg, n);
    const step = seg - Math.floor(seg / 2);
    const w = hann(seg);
    let wss = 0;
    for (let i = 0; i < seg; i++) wss += w[i] * w[i];
    const re = new Float64Array(this.nfft);
    const im = new Float64Array(this.nfft);
    for (let start = 0; start + seg <= n; start += step) {
      let mean = 0;
      for (let i = 0; i < seg; i++) mean += x[start + i];
      mean /= seg;
      re.fill(0);
      im.fill(0);
      for (let i = 0; i < seg; i++) re[i] = (x[start + i] - mean) * w[i];
      fftInPlace(re, im);
      const half = this.nfft / 2;
      for (let k = 0; k <= half; k++) {
        let p = (re[k] * re[k] + im[k] * im[k]) / (this.fs * wss);
        if (k > 0 && k < half) p *= 2;
        this.sum[k] += p;
      }
      this.count++;
    }
  }

  result(): Psd {
    const half = this.nfft / 2;
    const freqs = new Float64Array(half + 1);
    for (let k = 0; k <= half; k++) freqs[k] = (k * this.fs) / this.nfft;
    const power = new Float64Array(half + 1);
    if (this.count > 0) for (let k = 0; k <= half; k++) power[k] = this.sum[k] / this.count;
    return { freqs, power, segments: this.count };
  }
}

export interface LsdOptions {
  /** Band (Hz) over which the distance is taken; default 0.5-15 Hz (laughter motion lives there). */
  fLo?: number;
  fHi?: number;
  /** Floor added to both PSDs, relative to the reference's mean power in the band (default 1e-6). */
  relativeFloor?: number;
}

/**
 * Log-spectral distance in dB: sqrt(mean_k (10 log10((P_test + eps)/(P_ref + eps)))^2) over the
 * band's bins. The floor keeps a motionless signal finite (it then scores about 60 dB).
 */
export function logSpectralDistance(ref: Psd, test: Psd, opts: LsdOptions = {}): number {
  const fLo = opts.fLo ?? 0.5;
  const fHi = opts.fHi ?? 15;
  let mean = 0;
  let nb = 0;
  for (let k = 0; k < ref.freqs.length; k++) {
    if (ref.freqs[k] >= fLo && ref.freqs[k] <= fHi) {
      mean += ref.power[k];
      nb++;
    }
  }
  if (nb === 0) return Number.NaN;
  const eps = Math.max(1e-300, (opts.relativeFloor ?? 1e-6) * (mean / nb));
  let s = 0;
  for (let k = 0; k < ref.freqs.length; k++) {
    if (ref.freqs[k] < fLo || ref.freqs[k] > fHi) continue;
    const d = 10 * Math.log10((test.power[k] + eps) / (ref.power[k] + eps));
    s += d * d;
  }
  return Math.sqrt(s / nb);
}

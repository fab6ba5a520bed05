import { minimizeBrent } from './brent.ts';
import { CosineTransform } from './cosine-transform.ts';
import { type RealFft, realFft } from './fft.ts';
import { shortTermGrid } from './frame-grid.ts';
import { interpolateSinc } from './sinc-interpolation.ts';
import { interleavedSum } from './interleaved-sum.ts';

/**
 * Praat's "To Pitch (ac)" with its path finder, written from the description in algorithms.md 6.1
 * (Boersma 1993): Hann-windowed autocorrelation divided by the window's own autocorrelation,
 * up to 15 candidates per frame refined by windowed-sinc interpolation and Brent maximisation, then a
 * Viterbi path over the candidates with octave and voicing costs.
 */
export interface PitchParams {
  /** Frame step (s); 0.008 gives 125 frames per second. */
  timeStep: number;
  pitchFloor: number;
  pitchCeiling: number;
  maxCandidates: number;
  silenceThreshold: number;
  voicingThreshold: number;
  octaveCost: number;
  octaveJumpCost: number;
  voicedUnvoicedCost: number;
}

export const DEFAULT_PITCH_PARAMS: Readonly<PitchParams> = Object.freeze({
  timeStep: 0.008,
  pitchFloor: 75,
  pitchCeiling: 600,
  maxCandidates: 15,
  silenceThreshold: 0.03,
  voicingThreshold: 0.45,
  octaveCost: 0.01,
  octaveJumpCost: 0.35,
  voicedUnvoicedCost: 0.14,
});

/** Praat's pitch track on its own frame grid t_k = t1 + k dt (k = 0..nFrames-1). */
export interface PitchTrack {
  t1: number;
  dt: number;
  nFrames: number;
  /** F0 in Hz of the chosen candidate; 0 = unvoiced (as Praat writes it, and for f >= ceiling). */
  f0: Float64Array;
  /** Strength (normalised autocorrelation) of the chosen candidate; 0 when unvoiced. */
  strength: Float64Array;
  /** Praat's frame intensity: the local peak over the global peak, in [0, 1]. */
  intensity: Float64Array;
  /** The ceiling used for the voiced test (min(ceiling, fs / 2)). */
  ceiling: number;
}

/** Per-frame candidates: frame k holds count[k] (>= 1) candidates at k * maxCandidates; candidate 0 is unvoiced. */
export interface PitchCandidates {
  nFrames: number;
  maxCandidates: number;
  count: Uint8Array;
  frequency: Float64Array;
  strength: Float64Array;
  intensity: Float64Array;
}

export function resolvePitchParams(params: Partial<PitchParams> = {}): PitchParams {
  const p = { ...DEFAULT_PITCH_PARAMS, ...params };
  if (!(p.timeStep > 0) || !(p.pitchFloor > 0) || !(p.pitchCeiling > p.pitchFloor))
    throw new RangeError(
      `pitch parameters: need timeStep > 0 and 0 < floor < ceiling, got ${JSON.stringify(p)}`,
    );
  return p;
}

/**
 * Analysis of single frames: the window, its autocorrelation and the FFT are set up once per
 * sampling rate. Used by the offline track and by the streaming analyser.
 */
export class PitchFrameAnalyser {
  readonly fs: number;
  readonly dx: number;
  readonly params: PitchParams;
  readonly maxCandidates: number;
  /** Window duration (s) used for the frame grid: 3 periods of the floor. */
  readonly windowDuration: number;
  readonly nsampWindow: number;
  readonly halfWindow: number;
  readonly nsampPeriod: number;
  readonly halfPeriod: number;
  readonly ceiling: number;
  private readonly maximumLag: number;
  private readonly brentIxmax: number;
  /** r is computed for lags 0..lagsUsed (<= brentIxmax); the lags beyond are never read (NaN). */
  readonly lagsUsed: number;
  private readonly window: Float64Array;
  private readonly windowR: Float64Array;
  private readonly fft: RealFft;
  private readonly dct: CosineTransform;
  /** The windowed frame, zero-padded to the FFT length (the padding is never written). */
  private readonly frame: Float64Array;
  private readonly power: Float64Array;
  private readonly ac: Float64Array;
  /** Ranking score (strength - octaveCost log2(floor / f)) of each candidate of the current frame. */
  private readonly rank: Float64Array;
  /**
   * Below this intensity (local peak / global peak) no voiced candidate can be on the best path,
   * so the frame's autocorrelation is not computed (see the constructor).
   */
  readonly quietIntensity: number;
  /**
   * The exact early exits (quiet frames, refinement of candidates above the ceiling). Turning them
   * off gives the same track, only slower (tests/analysis/early-exits.test.ts checks that).
   */
  earlyExits = true;
  /** r[-ixmax..ixmax] stored at r[ixmax + k]. */
  private readonly r: Float64Array;
  private readonly rLength: number;
  /** Intensity of the last analysed frame. */
  lastIntensity = 0;

  constructor(fs: number, params: Partial<PitchParams> = {}) {
    const p = resolvePitchParams(params);
    this.params = p;
    this.fs = fs;
    const dx = 1 / fs;
    this.dx = dx;
    this.maxCandidates = Math.max(p.maxCandidates, Math.floor(p.pitchCeiling / p.pitchFloor));
    this.nsampPeriod = Math.floor(1 / dx / p.pitchFloor);
    this.halfPeriod = Math.floor(this.nsampPeriod / 2) + 1;
    this.ceiling = Math.min(p.pitchCeiling, 0.5 / dx);
    this.windowDuration = 3 / p.pitchFloor;
    const half = Math.floor(Math.floor(this.windowDuration / dx) / 2) - 1;
    if (half < 2)
      throw new RangeError(`sampling rate ${fs} Hz is too low for a pitch floor of ${p.pitchFloor} Hz`);
    this.halfWindow = half;
    const nw = 2 * half;
    this.nsampWindow = nw;
    this.maximumLag = Math.min(Math.floor(nw / 3) + 2, nw);
    this.brentIxmax = Math.floor(nw * 0.5);
    // The lags of r the analysis reads: the candidate search up to kEnd, the sinc interpolations
    // of depth 30 and 70 around lags < kEnd + 1.5, and those of depth 700 (f > 0.3 fs) around
    // lags < 4.4; plus a margin of 2. Any FFT length >= nw + lagsUsed gives these lags exactly
    // (the circular autocorrelation equals the linear one up to lag nfft - nw); Praat takes a
    // power of 2 >= 1.5 nw = nw + ixmax. The smallest 2^k, 3 * 2^k or 5 * 2^k is taken (2560
    // instead of 4096 at 44.1 kHz).
    const kEnd = Math.min(this.maximumLag, this.brentIxmax);
    this.lagsUsed = Math.min(this.brentIxmax, Math.max(kEnd + 72, 706));
    const nfft = fftSizeAtLeast(nw + this.lagsUsed);
    this.fft = realFft(nfft);
    this.dct = new CosineTransform(nfft / 2);
    this.window = new Float64Array(nw);
    for (let i = 0; i < nw; i++) this.window[i] = 0.5 - 0.5 * Math.cos((2 * Math.PI * (i + 1)) / (nw + 1));
    this.frame = new Float64Array(nfft);
    this.power = new Float64Array(nfft / 2 + 1);
    this.ac = new Float64Array(nfft / 2 + 1);
    this.rank = new Float64Array(this.maxCandidates);
    this.frame.set(this.window);
    this.autocorrelate();
    this.windowR = new Float64Array(this.lagsUsed + 1);
    // Stored as 1 / wR[k] (normalised to wR[0] = 1), so frames multiply instead of divide.
    for (let k = 0; k <= this.lagsUsed; k++) this.windowR[k] = this.ac[0] / this.ac[k];
    this.frame.fill(0);
    this.rLength = 2 * this.brentIxmax + 1;
    // NaN beyond lagsUsed: a read there would show in every result.
    this.r = new Float64Array(this.rLength).fill(Number.NaN);
    // Exact early exit. A voiced candidate scores at most 1 locally (strength <= 1, octave cost >= 0),
    // and putting the frame's unvoiced candidate in its place changes each of the path's two
    // transition costs by at most vuvCost. So when the unvoiced local score exceeds 1 + 2 vuvCost,
    // every path through a voiced candidate of the frame is beaten by the same path through the
    // unvoiced one, and the path finder's choice (hence F0 and strength) is the same without them.
    // Unvoiced score = voicing + 2 - intensity (1 + voicing) / silence (algorithms.md 6.1 step 6).
    const vuv = p.voicedUnvoicedCost * (0.01 / p.timeStep);
    const margin = p.voicingThreshold + 2 - 1 - 2 * vuv;
    this.quietIntensity =
      p.silenceThreshold > 0 && p.octaveCost >= 0 && p.octaveJumpCost >= 0 && vuv >= 0 && margin > 0
        ? (margin * p.silenceThreshold) / (1 + p.voicingThreshold)
        : 0;
  }

  /**
   * ac[0..ixmax] = inverse FFT of |FFT(frame)|^2, up to a constant factor (only ratios are used); the
   * power spectrum is real and even, so its inverse is a DCT-I of half the length.
   */
  private autocorrelate(): void {
    this.fft.power(this.frame, this.power);
    this.dct.transform(this.power, this.ac, this.lagsUsed);
  }

  /**
   * Candidates of the frame whose centre lies between samples left0 and left0 + 1 (0-based), written
   * to freq/strength at `base`. Needs x[left0 + 1 - nsampPeriod .. left0 + nsampPeriod] and the window
   * span; returns the number of candidates (>= 1; the first is unvoiced).
   */
  analyse(
    x: Float64Array,
    left0: number,
    globalPeak: number,
    freq: Float64Array,
    strength: Float64Array,
    base: number,
  ): number {
    const { nsampWindow: nw, halfWindow: half, nsampPeriod: np, window, frame, dx } = this;
    const right0 = left0 + 1;
    freq[base] = 0;
    strength[base] = 0;
    this.lastIntensity = 0;
    if (globalPeak === 0) return 1;

    // Local mean over [right0 - np, left0 + np] (2 np samples), in four partial sums.
    const localMean = interleavedSum(x, right0 - np, left0 + np) / (2 * np);

    // Windowed frame; the local peak is over the middle [lo, hi] (a period either side).
    const start = right0 - half;
    let lo = half - this.halfPeriod;
    let hi = half + this.halfPeriod - 1;
    if (lo < 0) lo = 0;
    if (hi > nw - 1) hi = nw - 1;
    let j = 0;
    for (; j < lo; j++) frame[j] = (x[start + j] - localMean) * window[j];
    let localPeak = 0;
    for (; j <= hi; j++) {
      const v = (x[start + j] - localMean) * window[j];
      frame[j] = v;
      const a = v < 0 ? -v : v;
      if (a > localPeak) localPeak = a;
    }
    for (; j < nw; j++) frame[j] = (x[start + j] - localMean) * window[j];
    const intensity = localPeak > globalPeak ? 1 : localPeak / globalPeak;
    this.lastIntensity = intensity;
    if (localPeak === 0 || (this.earlyExits && intensity < this.quietIntensity)) return 1;

    this.autocorrelate();
    const { ac, r, windowR, brentIxmax: ixmax } = this;
    const inv0 = 1 / ac[0];
    r[ixmax] = 1;
    const used = this.lagsUsed;
    for (let k = 1; k <= used; k++) {
      const v = ac[k] * inv0 * windowR[k];
      r[ixmax + k] = v;
      r[ixmax - k] = v;
    }

    const p = this.params;
    const maxCand = this.maxCandidates;
    const { rank } = this;
    const octaveCost = p.octaveCost;
    const floor = p.pitchFloor;
    const fsEff = 1 / dx;
    let n = 1;
    const kEnd = Math.min(this.maximumLag, ixmax);
    const halfVoicing = 0.5 * p.voicingThreshold;
    for (let k = 2; k < kEnd; k++) {
      const rk = r[ixmax + k];
      if (!(rk > halfVoicing)) continue;
      const rPrev = r[ixmax + k - 1];
      const rNext = r[ixmax + k + 1];
      if (!(rk > rPrev && rk >= rNext)) continue;
      const dr = 0.5 * (rNext - rPrev);
      const d2r = 2 * rk - rPrev - rNext;
      const f = fsEff / (k + dr / d2r);
      // Array coordinate (1-based, as the refinement's tolerance is relative to it) of the lag.
      const xArr = fsEff / f + ixmax + 1;
      let s = interpolateSinc(r, this.rLength, xArr - 1, 30);
      if (s > 1) s = 1 / s;
      // Ranked by strength - octaveCost log2(floor / f); a full list replaces its weakest.
      const score = s - octaveCost * Math.log2(floor / f);
      let place = -1;
      if (n < maxCand) {
        place = n++;
      } else {
        let weakest = 1;
        for (let i = 2; i < n; i++) if (rank[i] < rank[weakest]) weakest = i;
        if (score > rank[weakest]) place = weakest;
      }
      if (place >= 0) {
        freq[base + place] = f;
        strength[base + place] = s;
        rank[place] = score;
      }
    }

    // Refinement: maximise the interpolated autocorrelation around each candidate's lag.
    const rr = r;
    const len = this.rLength;
    for (let i = 1; i < n; i++) {
      const f = freq[base + i];
      const depth = f > 0.3 * fsEff ? 700 : 70;
      const mid = Math.round(fsEff / f + ixmax + 1);
      // The search stays within lags <= mid - ixmax - 1 + 1; if even that is above the ceiling, the
      // candidate ends above it whatever the refinement gives (f >= ceiling already), and the path
      // finder treats it as unvoiced, so its refinement cannot change the result.
      if (this.earlyExits && fsEff / (mid - ixmax) >= this.ceiling) continue;
      const best = minimizeBrent((xa) => -interpolateSinc(rr, len, xa - 1, depth), mid - 1, mid + 1, 1e-10);
      const lag = best.x - ixmax - 1;
      let s = -best.fx;
      if (s > 1) s = 1 / s;
      freq[base + i] = fsEff / lag;
      strength[base + i] = s;
    }
    return n;
  }
}

/** The smallest real FFT size 2^k, 3 * 2^k or 5 * 2^k (k >= 1) that is >= n and >= 8. */
function fftSizeAtLeast(n: number): number {
  let best = Number.POSITIVE_INFINITY;
  for (const base of [1, 3, 5]) {
    let v = 2 * base;
    while (v < n || v < 8) v *= 2;
    if (v < best) best = v;
  }
  return best;
}

/** Global peak for the silence test: max |x - mean(x)| over the whole sound. */
export function globalPeakOf(x: Float64Array): number {
  const mean = interleavedSum(x, 0, x.length - 1) / x.length;
  let peak = 0;
  for (let j = 0; j < x.length; j++) {
    const v = Math.abs(x[j] - mean);
    if (v > peak) peak = v;
  }
  return peak;
}

/** Candidates of every frame of Praat's grid for a whole sound. */
export function pitchCandidates(
  x: Float64Array,
  fs: number,
  params: Partial<PitchParams> = {},
): { candidates: PitchCandidates; t1: number; dt: number; analyser: PitchFrameAnalyser } {
  const analyser = new PitchFrameAnalyser(fs, params);
  const dt = analyser.params.timeStep;
  const grid = shortTermGrid(x.length, fs, analyser.windowDuration, dt);
  const nFrames = grid.nFrames;
  const candidates = allocatePitchCandidates(nFrames, analyser.maxCandidates);
  const globalPeak = nFrames > 0 ? globalPeakOf(x) : 0;
  analysePitchFrames(analyser, x, grid.t1, globalPeak, candidates, 0, nFrames);
  return { candidates, t1: grid.t1, dt, analyser };
}

/** Zeroed candidate arrays for nFrames frames (on `alloc`'s buffers, e.g. SharedArrayBuffers). */
export function allocatePitchCandidates(
  nFrames: number,
  maxCandidates: number,
  alloc: (bytes: number) => ArrayBufferLike = (bytes) => new ArrayBuffer(bytes),
): PitchCandidates {
  const n = nFrames * maxCandidates;
  return {
    nFrames,
    maxCandidates,
    count: new Uint8Array(alloc(nFrames)),
    frequency: new Float64Array(alloc(8 * n)),
    strength: new Float64Array(alloc(8 * n)),
    intensity: new Float64Array(alloc(8 * nFrames)),
  };
}

/**
 * Candidates of frames from..to-1 of the grid t_k = t1 + k timeStep, written into `c` (the arrays of
 * all frames). Each frame depends only on x, the global peak and the settings, so disjoint frame
 * ranges can be analysed in any order or in parallel (src/analysis/node/parallel-analysis.ts) with
 * the same result as one pass.
 */
export function analysePitchFrames(
  analyser: PitchFrameAnalyser,
  x: Float64Array,
  t1: number,
  globalPeak: number,
  c: PitchCandidates,
  from: number,
  to: number,
): void {
  const dt = analyser.params.timeStep;
  const mc = c.maxCandidates;
  const dx = 1 / analyser.fs;
  const x1 = 0.5 * dx;
  for (let k = from; k < to; k++) {
    const t = t1 + k * dt;
    const left0 = Math.floor((t - x1) / dx + 1) - 1;
    c.count[k] = analyser.analyse(x, left0, globalPeak, c.frequency, c.strength, k * mc);
    c.intensity[k] = analyser.lastIntensity;
  }
}

/** Scores of the path finder (algorithms.md 6.1 step 6), shared by the offline and streaming versions. */
export class PathScores {
  readonly ceiling: number;
  private readonly voicing: number;
  private readonly silence: number;
  private readonly octaveCost: number;
  readonly octaveJumpCost: number;
  readonly vuvCost: number;

  constructor(params: PitchParams, ceiling: number) {
    const correction = 0.01 / params.timeStep;
    this.ceiling = ceiling;
    this.voicing = params.voicingThreshold;
    this.silence = params.silenceThreshold;
    this.octaveCost = params.octaveCost;
    this.octaveJumpCost = params.octaveJumpCost * correction;
    this.vuvCost = params.voicedUnvoicedCost * correction;
  }

  voiced(f: number): boolean {
    return f > 0 && f < this.ceiling;
  }

  local(f: number, s: number, intensity: number): number {
    if (this.voiced(f)) return s - this.octaveCost * Math.log2(this.ceiling / f);
    const u = this.silence <= 0 ? 0 : 2 - intensity / (this.silence / (1 + this.voicing));
    return this.voicing + Math.max(u, 0);
  }

  transition(f1: number, f2: number): number {
    const v1 = this.voiced(f1);
    const v2 = this.voiced(f2);
    if (!v2) return v1 ? this.vuvCost : 0;
    if (!v1) return this.vuvCost;
    return this.octaveJumpCost * Math.abs(Math.log2(f1 / f2));
  }
}

/** Viterbi over all frames; returns the chosen candidate index per frame. */
export function findPath(c: PitchCandidates, scores: PathScores): Int32Array {
  const { nFrames, maxCandidates: mc, count, frequency: fr, strength: st, intensity } = c;
  const choice = new Int32Array(nFrames);
  if (nFrames === 0) return choice;
  const psi = new Int32Array(nFrames * mc);
  let prev = new Float64Array(mc);
  let cur = new Float64Array(mc);
  for (let j = 0; j < count[0]; j++) prev[j] = scores.local(fr[j], st[j], intensity[0]);
  for (let t = 1; t < nFrames; t++) {
    const b = t * mc;
    const pb = b - mc;
    const np = count[t - 1];
    for (let j = 0; j < count[t]; j++) {
      const f2 = fr[b + j];
      const local = scores.local(f2, st[b + j], intensity[t]);
      let best = Number.NEGATIVE_INFINITY;
      let place = 0;
      for (let i = 0; i < np; i++) {
        const value = prev[i] - scores.transition(fr[pb + i], f2) + local;
        if (value > best) {
          best = value;
          place = i;
        }
      }
      cur[j] = best;
      psi[b + j] = place;
    }
    const tmp = prev;
    prev = cur;
    cur = tmp;
  }
  let place = 0;
  const last = count[nFrames - 1];
  for (let j = 1; j < last; j++) if (prev[j] > prev[place]) place = j;
  for (let t = nFrames - 1; t >= 0; t--) {
    choice[t] = place;
    place = psi[t * mc + place];
  }
  return choice;
}

/**
 * Praat's "To Pitch (ac)" on a whole sound (mono samples, fs in Hz, first sample at t = dx / 2).
 * A sound shorter than the window (3 / floor, 40 ms at 75 Hz) gives zero frames.
 */
export function praatPitch(
  samples: ArrayLike<number>,
  fs: number,
  params: Partial<PitchParams> = {},
): PitchTrack {
  const x = samples instanceof Float64Array ? samples : Float64Array.from(samples);
  const { candidates, t1, dt, analyser } = pitchCandidates(x, fs, params);
  return pitchTrackFromCandidates(candidates, t1, dt, analyser.params, analyser.ceiling);
}

/** The path finder over all frames' candidates, and the track it chooses (praatPitch's last step). */
export function pitchTrackFromCandidates(
  candidates: PitchCandidates,
  t1: number,
  dt: number,
  params: PitchParams,
  ceiling: number,
): PitchTrack {
  const scores = new PathScores(params, ceiling);
  const choice = findPath(candidates, scores);
  const n = candidates.nFrames;
  const f0 = new Float64Array(n);
  const strength = new Float64Array(n);
  const mc = candidates.maxCandidates;
  for (let t = 0; t < n; t++) {
    const f = candidates.frequency[t * mc + choice[t]];
    if (scores.voiced(f)) {
      f0[t] = f;
      strength[t] = candidates.strength[t * mc + choice[t]];
    }
  }
  return { t1, dt, nFrames: n, f0, strength, intensity: candidates.intensity, ceiling };
}

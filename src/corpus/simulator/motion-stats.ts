/**
 * Motion figures of a (simulated or any) corpus, measured from what an episode file holds (audio,
 * transcription, motion) and nothing the simulator knows internally, so the same numbers can be
 * taken on another corpus:
 * - pooled within-episode sd of torso and head pitch (deg);
 * - rms of torso and head pitch band-passed to 3-6 Hz (the laugh-pulse band, laughter-facts.md:
 *   pulses at 4.3-5.6 Hz) inside bouts; a sinusoidal shake of p deg peak to peak has rms p / 2.83;
 * - lean back of the torso and tilt back of the head (deg, relative to the episode's opening
 *   posture, 0.4 s moving average: the slow part), per episode;
 * - pooled lagged correlation (z-scored per episode, as src/evaluation's definition) of audio
 *   energy (dB, floored 50 dB under the episode's loudest frame) with torso-pitch velocity, and of
 *   torso-pitch velocity with head-pitch velocity (positive lag = the second follows), +-0.3 s.
 * Bouts are read from the transcription: voiced laugh phones, +-0.1 s, gaps under 0.3 s closed.
 */
import { centredMovingAverage } from '../../analysis/moving-average.ts';
import { centredSumOfSquares } from '../../core/moments.ts';
import { FPS, STREAMS } from '../../core/streams.ts';
import type { Episode } from '../../core/types.ts';

const HEAD_PITCH = STREAMS.indexOf('head_pitch');
const TORSO_PITCH = STREAMS.indexOf('torso_pitch');
const VOICED = new Set(['a', 'e', 'ic', 'o', 'grunt', 'cackle', 'nasal']);
export const MAX_LAG_S = 0.3;

/** Frames inside bouts (from the transcription's voiced laugh phones). */
function boutMask(e: Episode): Uint8Array {
  const fps = e.motion.fps;
  const n = e.motion.streams[0].length;
  const mask = new Uint8Array(n);
  const spans: [number, number][] = [];
  for (const p of e.phones) {
    if (!VOICED.has(p.label)) continue;
    const s = p.start - 0.1;
    const t = p.end + 0.1;
    const last = spans[spans.length - 1];
    if (last && s - last[1] < 0.3) last[1] = t;
    else spans.push([s, t]);
  }
  for (const [s, t] of spans)
    for (let i = Math.max(0, Math.ceil(s * fps)); i < Math.min(n, t * fps); i++) mask[i] = 1;
  return mask;
}

/** RBJ biquad, run forward then backward (zero phase). */
function biquad(x: Float64Array, b: number[], a: number[]): Float64Array {
  const run = (src: Float64Array, rev: boolean): Float64Array => {
    const out = new Float64Array(src.length);
    let x1 = 0;
    let x2 = 0;
    let y1 = 0;
    let y2 = 0;
    // Start from the first sample's steady state, so the edge does not ring.
    const first = src[rev ? src.length - 1 : 0] ?? 0;
    const dc = (b[0] + b[1] + b[2]) / (1 + a[1] + a[2]);
    x1 = x2 = first;
    y1 = y2 = first * dc;
    for (let k = 0; k < src.length; k++) {
      const i = rev ? src.length - 1 - k : k;
      const y = b[0] * src[i] + b[1] * x1 + b[2] * x2 - a[1] * y1 - a[2] * y2;
      x2 = x1;
      x1 = src[i];
      y2 = y1;
      y1 = y;
      out[i] = y;
    }
    return out;
  };
  return run(run(x, false), true);
}

function lowPassCoeffs(f: number, fs: number): [number[], number[]] {
  const w = (2 * Math.PI * f) / fs;
  const al = Math.sin(w) / Math.SQRT2;
  const c = Math.cos(w);
  const a0 = 1 + al;
  return [
    [(1 - c) / 2 / a0, (1 - c) / a0, (1 - c) / 2 / a0],
    [1, (-2 * c) / a0, (1 - al) / a0],
  ];
}

function highPassCoeffs(f: number, fs: number): [number[], number[]] {
  const w = (2 * Math.PI * f) / fs;
  const al = Math.sin(w) / Math.SQRT2;
  const c = Math.cos(w);
  const a0 = 1 + al;
  return [
    [(1 + c) / 2 / a0, -(1 + c) / a0, (1 + c) / 2 / a0],
    [1, (-2 * c) / a0, (1 - al) / a0],
  ];
}

/** Zero-phase band-pass (Butterworth high-pass then low-pass, each run both ways). */
export function bandPass(x: ArrayLike<number>, fs: number, lo: number, hi: number): Float64Array {
  const [bh, ah] = highPassCoeffs(lo, fs);
  const [bl, al] = lowPassCoeffs(hi, fs);
  return biquad(biquad(Float64Array.from(x), bh, ah), bl, al);
}

/** Central-difference velocity (deg/s). */
export function velocity(x: ArrayLike<number>, fps: number): Float64Array {
  const n = x.length;
  const v = new Float64Array(n);
  for (let i = 0; i < n; i++) v[i] = ((x[Math.min(n - 1, i + 1)] - x[Math.max(0, i - 1)]) * fps) / 2;
  return v;
}

/** Audio energy (dB of the rms over 25 ms around each motion frame), floored 50 dB under the peak. */
export function energyDb(e: Episode): Float64Array {
  const x = e.audio.channels[0];
  const fs = e.audio.sampleRate;
  const n = e.motion.streams[0].length;
  const half = Math.round(0.0125 * fs);
  const out = new Float64Array(n);
  let max = Number.NEGATIVE_INFINITY;
  for (let k = 0; k < n; k++) {
    const c = Math.round((k / e.motion.fps) * fs);
    let s = 0;
    let m = 0;
    for (let i = Math.max(0, c - half); i < Math.min(x.length, c + half); i++) {
      s += x[i] * x[i];
      m++;
    }
    out[k] = 10 * Math.log10(s / Math.max(1, m) + 1e-20);
    max = Math.max(max, out[k]);
  }
  for (let k = 0; k < n; k++) out[k] = Math.max(out[k], max - 50);
  return out;
}

function zscore(x: ArrayLike<number>): Float64Array | null {
  const n = x.length;
  let m = 0;
  for (let i = 0; i < n; i++) m += x[i];
  m /= n;
  let v = 0;
  for (let i = 0; i < n; i++) v += (x[i] - m) ** 2;
  const sd = Math.sqrt(v / n);
  if (!(sd > 1e-12)) return null;
  return Float64Array.from(x, (y) => (y - m) / sd);
}

/** Sums of z-score products per lag (-maxLag..maxLag) and their counts: mergeable over episodes. */
export interface LagSums {
  sum: number[];
  count: number[];
}

export function lagSums(x: ArrayLike<number>, y: ArrayLike<number>, maxLag: number): LagSums {
  const n = Math.min(x.length, y.length);
  const zx = zscore(Array.prototype.slice.call(x, 0, n));
  const zy = zscore(Array.prototype.slice.call(y, 0, n));
  const sum: number[] = [];
  const count: number[] = [];
  for (let lag = -maxLag; lag <= maxLag; lag++) {
    const lo = Math.max(0, -lag);
    const hi = Math.min(n, n - lag);
    let s = 0;
    if (zx && zy) for (let t = lo; t < hi; t++) s += zx[t] * zy[t + lag];
    sum.push(s);
    count.push(Math.max(0, hi - lo));
  }
  return { sum, count };
}

export function addLagSums(a: LagSums | null, b: LagSums): LagSums {
  if (!a) return { sum: [...b.sum], count: [...b.count] };
  return { sum: a.sum.map((s, i) => s + b.sum[i]), count: a.count.map((c, i) => c + b.count[i]) };
}

/** The largest |r| of pooled lag sums, with its lag (s). */
export function peakCorrelation(s: LagSums, fps: number): { r: number; lagS: number } {
  const maxLag = (s.sum.length - 1) / 2;
  let best = 0;
  let bestR = 0;
  s.sum.forEach((v, i) => {
    const r = s.count[i] > 0 ? v / s.count[i] : 0;
    if (Math.abs(r) > Math.abs(bestR)) {
      bestR = r;
      best = i;
    }
  });
  return { r: bestR, lagS: (best - maxLag) / fps };
}

/** Per-episode motion measures; the sums pool over episodes (see poolMotion). */
export interface EpisodeMotionStats {
  fps: number;
  frames: number;
  boutFrames: number;
  /** Sums of squared deviations from the episode mean (torso pitch, head pitch). */
  torsoPitchSs: number;
  headPitchSs: number;
  /** Sums of squares of the 3-6 Hz band inside bouts. */
  torsoBandSs: number;
  headBandSs: number;
  /** Sum of squares of torso pitch in the 1.3-3.7 Hz body-movement band, whole episode. */
  torsoSlowSs: number;
  leanBackDeg: number;
  headTiltBackDeg: number;
  energyTorsoVel: LagSums;
  torsoHeadVel: LagSums;
}

export function episodeMotionStats(e: Episode): EpisodeMotionStats {
  const fps = e.motion.fps;
  const tp = e.motion.streams[TORSO_PITCH];
  const hp = e.motion.streams[HEAD_PITCH];
  const n = tp.length;
  const mask = boutMask(e);
  const bandSs = (x: ArrayLike<number>) => {
    const b = bandPass(x, fps, 3, 6);
    let s = 0;
    for (let i = 0; i < n; i++) if (mask[i]) s += b[i] * b[i];
    return s;
  };
  // Lean back: how far the slow posture goes backward (negative pitch) from the opening posture.
  const back = (x: ArrayLike<number>) => {
    const lp = centredMovingAverage(x, Math.round(0.2 * fps));
    const open = lp[Math.min(n - 1, Math.round(0.05 * fps))];
    let min = open;
    for (const v of lp) min = Math.min(min, v);
    return open - min;
  };
  const maxLag = Math.round(MAX_LAG_S * fps);
  const vt = velocity(tp, fps);
  let boutFrames = 0;
  for (const m of mask) boutFrames += m;
  return {
    fps,
    frames: n,
    boutFrames,
    torsoPitchSs: centredSumOfSquares(tp, n),
    headPitchSs: centredSumOfSquares(hp, n),
    torsoBandSs: bandSs(tp),
    headBandSs: bandSs(hp),
    torsoSlowSs: bandPass(tp, fps, 1.3, 3.7).reduce((a, v) => a + v * v, 0),
    leanBackDeg: back(tp),
    headTiltBackDeg: back(hp),
    energyTorsoVel: lagSums(energyDb(e), vt, maxLag),
    torsoHeadVel: lagSums(vt, velocity(hp, fps), maxLag),
  };
}

export interface MotionSummary {
  episodes: number;
  torsoPitchSdDeg: number;
  headPitchSdDeg: number;
  /** 3-6 Hz rms inside bouts (deg). */
  torsoPitchBandRmsDeg: number;
  headPitchBandRmsDeg: number;
  /** 1.3-3.7 Hz rms of torso pitch (deg): the slower body movement (Mancini et al. 2012). */
  torsoPitchSlowRmsDeg: number;
  /** Lean back / head tilt back: median and maximum over the episodes (deg). */
  leanBackMedianDeg: number;
  leanBackMaxDeg: number;
  headTiltBackMedianDeg: number;
  headTiltBackMaxDeg: number;
  energyTorsoVelPeak: { r: number; lagS: number };
  torsoHeadVelPeak: { r: number; lagS: number };
}

export function poolMotion(stats: EpisodeMotionStats[]): MotionSummary {
  const fps = stats[0]?.fps ?? FPS;
  let frames = 0;
  let bout = 0;
  let tSs = 0;
  let hSs = 0;
  let tB = 0;
  let hB = 0;
  let slow = 0;
  let et: LagSums | null = null;
  let th: LagSums | null = null;
  for (const s of stats) {
    frames += s.frames;
    bout += s.boutFrames;
    tSs += s.torsoPitchSs;
    hSs += s.headPitchSs;
    tB += s.torsoBandSs;
    hB += s.headBandSs;
    slow += s.torsoSlowSs;
    et = addLagSums(et, s.energyTorsoVel);
    th = addLagSums(th, s.torsoHeadVel);
  }
  const med = (a: number[]) => {
    const b = [...a].sort((x, y) => x - y);
    return b.length ? (b[(b.length - 1) >> 1] + b[b.length >> 1]) / 2 : 0;
  };
  const r3 = (x: number) => Math.round(x * 1000) / 1000;
  const peak = (s: LagSums | null) => {
    const p = s ? peakCorrelation(s, fps) : { r: 0, lagS: 0 };
    return { r: r3(p.r), lagS: r3(p.lagS) };
  };
  const lean = stats.map((s) => s.leanBackDeg);
  const tilt = stats.map((s) => s.headTiltBackDeg);
  return {
    episodes: stats.length,
    torsoPitchSdDeg: r3(Math.sqrt(tSs / Math.max(1, frames))),
    headPitchSdDeg: r3(Math.sqrt(hSs / Math.max(1, frames))),
    torsoPitchBandRmsDeg: r3(Math.sqrt(tB / Math.max(1, bout))),
    headPitchBandRmsDeg: r3(Math.sqrt(hB / Math.max(1, bout))),
    torsoPitchSlowRmsDeg: r3(Math.sqrt(slow / Math.max(1, frames))),
    leanBackMedianDeg: r3(med(lean)),
    leanBackMaxDeg: r3(Math.max(0, ...lean)),
    headTiltBackMedianDeg: r3(med(tilt)),
    headTiltBackMaxDeg: r3(Math.max(0, ...tilt)),
    energyTorsoVelPeak: peak(et),
    torsoHeadVelPeak: peak(th),
  };
}

/** A fixed-width table of per-subject summaries, for the CLI. */
export function motionTable(perSubject: Record<string, MotionSummary>): string {
  const head =
    'subject  torso sd  head sd  torso 3-6Hz  head 3-6Hz  torso 1.3-3.7Hz  lean med/max  tilt med/max  energy~torsoVel r (lag)  torso~headVel r (lag)';
  const f = (x: number, w: number, d = 2) => x.toFixed(d).padStart(w);
  const rows = Object.entries(perSubject).map(
    ([id, s]) =>
      `${id.padEnd(7)} ${f(s.torsoPitchSdDeg, 9)} ${f(s.headPitchSdDeg, 8)} ${f(s.torsoPitchBandRmsDeg, 12)} ${f(s.headPitchBandRmsDeg, 11)} ${f(s.torsoPitchSlowRmsDeg, 15)} ${f(s.leanBackMedianDeg, 7, 1)}/${f(s.leanBackMaxDeg, 4, 1)} ${f(s.headTiltBackMedianDeg, 8, 1)}/${f(s.headTiltBackMaxDeg, 4, 1)} ${f(s.energyTorsoVelPeak.r, 16)} (${f(s.energyTorsoVelPeak.lagS, 5)} s) ${f(s.torsoHeadVelPeak.r, 14)} (${f(s.torsoHeadVelPeak.lagS, 5)} s)`,
  );
  return [head, ...rows].join('\n');
}

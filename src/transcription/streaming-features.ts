/**
 * The phone classifier's input, frame by frame from a stream of samples (live microphone): the same
 * base features as frame-features.ts (20 log-mel levels and the Praat energy relative to the
 * recording's reference, voicing, log F0 relative to the median voiced F0, deltas) stacked with the
 * context frames at CONTEXT_OFFSETS, with a bounded look-ahead: frame t's row is made as soon as the
 * base features of frame t + lookahead are final, and context beyond that frame is clamped to it,
 * exactly as the offline features clamp at a recording's last frame.
 *
 * Differences from the offline features, by design (they follow from not knowing the future):
 * - the reference level (95th percentile of the energy) and the median voiced F0 are running values
 *   over the last `historySeconds` (re-estimated every REESTIMATE frames), not the whole recording's;
 * - pitch and energy are the streaming Praat analysis (src/analysis/streaming.ts, fixed-lag path);
 * - offsets past t + lookahead (and deltas past it) see that frame, not the true future.
 */
import { StreamingAnalyser } from '../analysis/streaming.ts';
import { realFft } from '../analysis/fft.ts';
import { DEFAULT_LOG_MEL, melFilterbank } from './log-mel.ts';
import {
  BASE_DIM,
  baseFeaturesOfSignal,
  CONTEXT_OFFSETS,
  FEATURE_FPS,
  type FeatureOptions,
  INPUT_DIM,
  N_MEL,
  rawReferenceLevel,
  referenceLevel,
  STATIC_DIM,
} from './frame-features.ts';

export interface StreamingFeatureOptions {
  /** Future frames of base features a row may use (context beyond is clamped); default 3 (24 ms). */
  lookahead?: number;
  /** The pitch path finder's look-ahead in frames (streaming.ts); default 1. */
  pitchLag?: number;
  /** The model's per-recording options (its sidecar's featureOptions). */
  featureOptions?: FeatureOptions;
  /** Seconds of past frames the running reference and median F0 are taken over; default 10. */
  historySeconds?: number;
}

/** One frame's acoustic values, with its classifier row. */
export interface StreamingRow {
  index: number;
  /** Hz, 0 = unvoiced. */
  f0: number;
  /** Praat intensity, dB. */
  db: number;
  /** Running reference level (dB) the row's levels are relative to. */
  referenceDb: number;
  /** INPUT_DIM values, not yet normalised by the model's mean and sd. */
  x: Float32Array;
}

// The relative floor of frame-features.ts, read from it rather than copied: a silent frame's relative energy.
const FLOOR_REL_DB = baseFeaturesOfSignal({
  sampleRate: 8000,
  mono: new Float32Array(80),
  features: {
    fps: FEATURE_FPS,
    pitchHz: new Float64Array(1),
    energyDb: Float64Array.of(Number.NEGATIVE_INFINITY),
  },
}).data[N_MEL];
/** Far below any reference minus the relative floor, so that only the relative floor acts (as offline). */
const MEL_FLOOR_DB = referenceLevel([]) + FLOOR_REL_DB - 5;
const DELTA_SPAN = 2;
const REESTIMATE = 16;
const MAX_BACK = -Math.min(0, ...CONTEXT_OFFSETS);

export class StreamingFrameFeatures {
  readonly sampleRate: number;
  readonly lookahead: number;
  private readonly analyser: StreamingAnalyser;
  private readonly options: FeatureOptions;
  private readonly history: number;
  // Samples for the mel windows: buf[i - base] is absolute sample i.
  private buf = new Float32Array(1 << 15);
  private base = 0;
  private len = 0;
  private readonly winLen: number;
  private readonly halfWin: number;
  private readonly win: Float64Array;
  private readonly fft: ReturnType<typeof realFft>;
  private readonly bands: ReturnType<typeof melFilterbank>;
  private readonly scale: number;
  private readonly frame: Float64Array;
  private readonly re: Float64Array;
  private readonly im: Float64Array;
  // Per-frame rings (absolute mel dB, energy dB, f0), RING frames deep.
  private static readonly RING = 64;
  private readonly mel = new Float32Array(StreamingFrameFeatures.RING * N_MEL);
  private readonly db = new Float64Array(StreamingFrameFeatures.RING);
  private readonly f0 = new Float64Array(StreamingFrameFeatures.RING);
  private nextMel = 0;
  /** Frames with final pitch and energy (the analyser's output so far). */
  private nextAcoustic = 0;
  private nextRow = 0;
  // Running reference and median F0 over the history.
  private readonly histDb: Float64Array;
  private readonly histF0: Float64Array;
  private refDb = referenceLevel([]);
  private rawRefDb = Number.NEGATIVE_INFINITY;
  private pitchRef = 300;
  private readonly stat = new Float32Array((MAX_BACK + 64) * STATIC_DIM);

  constructor(sampleRate: number, options: StreamingFeatureOptions = {}) {
    this.sampleRate = sampleRate;
    this.lookahead = Math.max(0, Math.floor(options.lookahead ?? 3));
    if (this.lookahead > 40) throw new RangeError('lookahead: at most 40 frames');
    this.options = options.featureOptions ?? {};
    this.analyser = new StreamingAnalyser(sampleRate, { lag: options.pitchLag ?? 1 });
    this.history = Math.max(1, Math.round((options.historySeconds ?? 10) * FEATURE_FPS));
    this.histDb = new Float64Array(this.history);
    this.histF0 = new Float64Array(this.history);
    // The log-mel analysis of log-mel.ts (25 ms Hann, frame k centred at k / fps).
    const o = DEFAULT_LOG_MEL;
    this.winLen = Math.max(2, Math.round(o.windowSeconds * sampleRate));
    let nFft = 4;
    while (nFft < this.winLen) nFft <<= 1;
    this.fft = realFft(nFft);
    this.win = new Float64Array(this.winLen);
    let sumW2 = 0;
    for (let i = 0; i < this.winLen; i++) {
      this.win[i] = 0.5 - 0.5 * Math.cos((2 * Math.PI * (i + 0.5)) / this.winLen);
      sumW2 += this.win[i] * this.win[i];
    }
    this.bands = melFilterbank(nFft, sampleRate, N_MEL, o.fMin, o.fMax);
    this.scale = 2 / (nFft * sumW2);
    this.frame = new Float64Array(nFft);
    this.re = new Float64Array(nFft / 2 + 1);
    this.im = new Float64Array(nFft / 2 + 1);
    this.halfWin = Math.floor(this.winLen / 2);
  }

  /** Seconds from a frame's sound until its row can be made (look-ahead plus the analysis windows). */
  get latencySeconds(): number {
    return (
      this.lookahead / FEATURE_FPS +
      Math.max(this.analyser.latencySeconds, (this.winLen - this.halfWin) / this.sampleRate)
    );
  }

  /** Feeds samples; returns the rows that became ready, in frame order. */
  push(samples: Float32Array): StreamingRow[] {
    this.append(samples);
    const out: StreamingRow[] = [];
    // Frame by frame, so that a long block cannot run the per-frame rings over.
    for (const f of this.analyser.push(samples)) {
      this.acoustic(f.index, f.f0, f.db);
      this.melFrames();
      out.push(...this.rows(false));
    }
    this.melFrames();
    out.push(...this.rows(false));
    return out;
  }

  /** End of the stream: the remaining rows, with the context clamped at the last frame. */
  flush(): StreamingRow[] {
    const out: StreamingRow[] = [];
    for (const f of this.analyser.flush()) {
      this.acoustic(f.index, f.f0, f.db);
      this.melFrames(true);
      out.push(...this.rows(false));
    }
    this.melFrames(true);
    out.push(...this.rows(true));
    return out;
  }

  private append(x: Float32Array): void {
    // Keep what the next mel windows need (from the next frame's window start).
    const keepFrom = Math.max(0, Math.min(this.base + this.len, this.windowStart(this.nextMel)));
    if (keepFrom > this.base) {
      const drop = keepFrom - this.base;
      this.buf.copyWithin(0, drop, this.len);
      this.base += drop;
      this.len -= drop;
    }
    if (this.len + x.length > this.buf.length) {
      const grown = new Float32Array(Math.max(this.buf.length * 2, this.len + x.length));
      grown.set(this.buf.subarray(0, this.len));
      this.buf = grown;
    }
    this.buf.set(x, this.len);
    this.len += x.length;
  }

  private windowStart(k: number): number {
    return Math.round((k / FEATURE_FPS) * this.sampleRate) - this.halfWin;
  }

  private melFrames(atEnd = false): void {
    const end = this.base + this.len;
    const R = StreamingFrameFeatures.RING;
    while (this.nextMel - this.nextRow < R - 1) {
      const start = this.windowStart(this.nextMel);
      if (start + this.winLen > end && !(atEnd && this.nextMel < this.nextAcoustic)) break;
      const fr = this.frame;
      fr.fill(0);
      for (let i = 0; i < this.winLen; i++) {
        const j = start + i;
        if (j >= this.base && j < end) fr[i] = this.buf[j - this.base] * this.win[i];
      }
      this.fft.forward(fr, this.re, this.im);
      const o = (this.nextMel % R) * N_MEL;
      const powerFloor = 4e-10 * 10 ** (MEL_FLOOR_DB / 10);
      for (let b = 0; b < N_MEL; b++) {
        const { first, weights } = this.bands[b];
        let p = 0;
        for (let i = 0; i < weights.length; i++) {
          const kk = first + i;
          p += weights[i] * (this.re[kk] * this.re[kk] + this.im[kk] * this.im[kk]);
        }
        this.mel[o + b] = 10 * Math.log10(Math.max(p * this.scale, powerFloor) / 4e-10);
      }
      this.nextMel++;
    }
  }

  private acoustic(k: number, f0: number, db: number): void {
    const R = StreamingFrameFeatures.RING;
    this.db[k % R] = db;
    this.f0[k % R] = f0;
    this.histDb[k % this.history] = db;
    this.histF0[k % this.history] = f0;
    this.nextAcoustic = k + 1;
    if (k % REESTIMATE === 0 || k < REESTIMATE) {
      const n = Math.min(this.nextAcoustic, this.history);
      const e = this.histDb.subarray(0, n);
      this.rawRefDb = rawReferenceLevel(e);
      this.refDb = referenceLevel(e);
      if (this.options.pitchRelativeToRecording) {
        const v: number[] = [];
        for (let i = 0; i < n; i++) if (this.histF0[i] > 0) v.push(this.histF0[i]);
        v.sort((a, b) => a - b);
        this.pitchRef = v.length > 0 ? v[v.length >> 1] : 300;
      }
    }
  }

  /** The running reference level (dB) the levels are relative to. */
  get referenceDb(): number {
    return this.refDb;
  }

  /** The 95th percentile of the recent energies before the 35 dB floor (the silence gate's "quiet" test). */
  get rawReferenceDb(): number {
    return this.rawRefDb;
  }

  private rows(atEnd: boolean): StreamingRow[] {
    const out: StreamingRow[] = [];
    const ready = Math.min(this.nextMel, this.nextAcoustic);
    for (;;) {
      const t = this.nextRow;
      if (t >= ready) break;
      if (!atEnd && t + this.lookahead >= ready) break;
      out.push(this.row(t, Math.min(ready - 1, t + this.lookahead)));
      this.nextRow++;
    }
    return out;
  }

  /** Static values (mel, energy, voicing, log F0) of frame k relative to the current reference. */
  private staticOf(k: number, out: Float32Array, o: number): void {
    const R = StreamingFrameFeatures.RING;
    const ref = this.refDb;
    const rel = (db: number): number =>
      Number.isFinite(db) ? Math.max(FLOOR_REL_DB, db - ref) : FLOOR_REL_DB;
    const m = (k % R) * N_MEL;
    for (let b = 0; b < N_MEL; b++) out[o + b] = rel(this.mel[m + b]);
    out[o + N_MEL] = rel(this.db[k % R]);
    const f0 = this.f0[k % R];
    const voiced = Number.isFinite(f0) && f0 > 0;
    out[o + N_MEL + 1] = voiced ? 1 : 0;
    out[o + N_MEL + 2] = voiced ? Math.log2(f0 / this.pitchRef) : 0;
  }

  /** Frame t's row, frames after `last` unknown (clamped to it, as the offline features at the end). */
  private row(t: number, last: number): StreamingRow {
    const first = Math.max(0, t - MAX_BACK);
    const S = STATIC_DIM;
    const st = this.stat;
    for (let k = first; k <= last; k++) this.staticOf(k, st, (k - first) * S);
    const at = (k: number) => (Math.min(last, Math.max(0, k)) - first) * S;
    const x = new Float32Array(INPUT_DIM);
    const c = at(t);
    for (let j = 0; j < STATIC_DIM; j++) x[j] = st[c + j];
    // Deltas of the mel levels and the energy: regression over +-2 frames, edges clamped.
    let norm = 0;
    for (let d = 1; d <= DELTA_SPAN; d++) norm += 2 * d * d;
    for (let j = 0; j <= N_MEL; j++) {
      let s = 0;
      for (let d = 1; d <= DELTA_SPAN; d++) s += d * (st[at(t + d) + j] - st[at(t - d) + j]);
      x[STATIC_DIM + j] = s / norm;
    }
    let p = BASE_DIM;
    for (const off of CONTEXT_OFFSETS) {
      const s = at(t + off);
      for (let j = 0; j < STATIC_DIM; j++) x[p++] = st[s + j];
    }
    const R = StreamingFrameFeatures.RING;
    return { index: t, f0: this.f0[t % R], db: this.db[t % R], referenceDb: this.refDb, x };
  }
}

import { LAUGH_PITCH_CEILING, LAUGH_PITCH_FLOOR } from './laugh-pitch-range.ts';
import { type IntensityParams, IntensityWindow } from './praat-intensity.ts';
import { PathScores, PitchFrameAnalyser, type PitchParams } from './praat-pitch.ts';

/**
 * Streaming Praat pitch + intensity (algorithms.md 6.4): samples arrive in blocks (an AudioWorklet's
 * 128-sample quanta, or anything else); every frame t_k = phase + k dt is analysed as soon as its
 * windows are complete, exactly as the offline analysis does, and the path finder runs as a
 * fixed-lag Viterbi: frame k's candidate is decided from the best path ending at frame k + lag.
 *
 * Differences from the offline analysis, by design:
 * - the path decision uses `lag` frames of future instead of the whole sound; it equals the offline
 *   choice wherever the best paths have merged within `lag` frames (away from voicing boundaries);
 * - the silence test's global peak is a running one (max |x - running mean| so far) unless a fixed
 *   `globalPeak` is given; early frames of a sound that gets louder later are judged against a
 *   smaller peak;
 * - frames whose pitch window reaches before the first sample (t < 20 ms) are unvoiced, and the
 *   intensity window is clipped at the start (t < 32 ms) and, at flush(), at the end, where the
 *   offline analysis has no frames.
 *
 * Latency of frame k's final values after its sound at t_k: max(pitch half window + lag dt,
 * intensity half window) plus the block size; see `latencySeconds`.
 */
export interface StreamingOptions {
  /**
   * Path-finder look-ahead in frames (default 3: 24 ms at 125 fps). At least the frames that are
   * complete anyway while the intensity window fills (1 at 8 ms steps) are used.
   */
  lag?: number;
  /** Time of frame 0 (s); default 0, the motion grid k / 125. */
  phase?: number;
  /** Fixed global peak for the silence test (e.g. the offline value); default: running peak. */
  globalPeak?: number;
  /** Praat pitch settings; the range defaults to the offline one (laugh-pitch-range.ts). */
  pitch?: Partial<PitchParams>;
  intensity?: Partial<Omit<IntensityParams, 'timeStep'>>;
}

export interface StreamFrame {
  index: number;
  time: number;
  /** Hz; 0 = unvoiced. */
  f0: number;
  strength: number;
  db: number;
}

const DEFAULT_LAG = 3;

export class StreamingAnalyser {
  readonly fs: number;
  readonly dt: number;
  readonly lag: number;
  readonly phase: number;
  private readonly pitch: PitchFrameAnalyser;
  private readonly win: IntensityWindow;
  private readonly scores: PathScores;
  private readonly mc: number;
  private readonly fixedPeak: number | undefined;

  // Sample buffer: buf[i - base] holds absolute sample i, for i in [base, base + len).
  private buf = new Float64Array(1 << 16);
  private base = 0;
  private len = 0;
  private sum = 0;
  private peak = 0;

  // Frames analysed so far (pitch candidates + path scores), and those already emitted.
  private nextPitch = 0;
  private nextDb = 0;
  private emitted = 0;
  // Ring of the last lag+1 frames: candidates, psi, and the per-frame intensity dB.
  private readonly ringSize: number;
  private readonly freq: Float64Array;
  private readonly str: Float64Array;
  private readonly count: Uint8Array;
  private readonly psi: Int32Array;
  private readonly db: Float64Array;
  /** Viterbi scores per ring slot (normalised so that each frame's best is 0). */
  private readonly delta: Float64Array;

  constructor(fs: number, options: StreamingOptions = {}) {
    this.fs = fs;
    this.pitch = new PitchFrameAnalyser(fs, {
      pitchFloor: LAUGH_PITCH_FLOOR,
      pitchCeiling: LAUGH_PITCH_CEILING,
      ...options.pitch,
    });
    this.dt = this.pitch.params.timeStep;
    this.win = new IntensityWindow(fs, { ...options.intensity, timeStep: this.dt });
    this.scores = new PathScores(this.pitch.params, this.pitch.ceiling);
    this.mc = this.pitch.maxCandidates;
    // Look-ahead frames whose pitch windows end before the intensity window of the frame itself
    // cost no latency, so the path decision always uses at least those.
    const pitchHalf = this.pitch.halfWindow;
    const freeLag = Math.max(0, Math.floor((this.win.half - pitchHalf - 2) / (this.dt * fs)));
    this.lag = Math.max(freeLag, Math.floor(options.lag ?? DEFAULT_LAG));
    this.phase = options.phase ?? 0;
    this.fixedPeak = options.globalPeak;
    this.ringSize = this.lag + 8;
    this.freq = new Float64Array(this.ringSize * this.mc);
    this.str = new Float64Array(this.ringSize * this.mc);
    this.count = new Uint8Array(this.ringSize);
    this.psi = new Int32Array(this.ringSize * this.mc);
    this.db = new Float64Array(this.ringSize);
    this.delta = new Float64Array(this.ringSize * this.mc);
  }

  /** Seconds from a frame's time until its final values can be emitted (excluding block buffering). */
  get latencySeconds(): number {
    const dx = 1 / this.fs;
    const pitchAhead = (this.pitch.halfWindow + 1) * dx + this.lag * this.dt;
    const intensityAhead = (this.win.half + 1) * dx;
    return Math.max(pitchAhead, intensityAhead);
  }

  private time(k: number): number {
    return this.phase + k * this.dt;
  }

  /** 0-based sample just left of frame k's centre (Praat's leftSample - 1). */
  private left0(k: number): number {
    const dx = 1 / this.fs;
    return Math.floor((this.time(k) - 0.5 * dx) / dx + 1) - 1;
  }

  private centre0(k: number): number {
    const dx = 1 / this.fs;
    return Math.round((this.time(k) - 0.5 * dx) / dx + 1) - 1;
  }

  /** Frame k's pitch window lies inside the samples [0, end). */
  private pitchReady(k: number, end: number): boolean {
    return this.left0(k) + this.pitch.halfWindow < end;
  }

  private dbReady(k: number, end: number): boolean {
    return this.centre0(k) + this.win.half < end;
  }

  /** First absolute sample index the next frames need. */
  private firstNeeded(): number {
    const p = this.pitch;
    return Math.min(
      this.left0(this.nextPitch) + 1 - Math.max(p.halfWindow, p.nsampPeriod),
      this.centre0(this.nextDb) - this.win.half,
    );
  }

  private append(samples: ArrayLike<number>): void {
    const n = samples.length;
    // Drop samples no future frame needs, then grow if still short of room.
    const keepFrom = Math.max(this.base, Math.min(this.base + this.len, this.firstNeeded()));
    if (keepFrom > this.base) {
      this.buf.copyWithin(0, keepFrom - this.base, this.len);
      this.len -= keepFrom - this.base;
      this.base = keepFrom;
    }
    if (this.len + n > this.buf.length) {
      const bigger = new Float64Array(Math.max(2 * this.buf.length, this.len + n));
      bigger.set(this.buf.subarray(0, this.len));
      this.buf = bigger;
    }
    const total0 = this.base + this.len;
    for (let i = 0; i < n; i++) {
      const v = samples[i];
      this.buf[this.len + i] = v;
      this.sum += v;
      const mean = this.sum / (total0 + i + 1);
      const a = Math.abs(v - mean);
      if (a > this.peak) this.peak = a;
    }
    this.len += n;
  }

  /** Feeds samples; returns the frames whose values became final. */
  push(samples: ArrayLike<number>): StreamFrame[] {
    this.append(samples);
    return this.advance(false);
  }

  /** End of stream: the frames still waiting for look-ahead, decided from the best final path. */
  flush(): StreamFrame[] {
    return this.advance(true);
  }

  private advance(atEnd: boolean): StreamFrame[] {
    const out: StreamFrame[] = [];
    const end = this.base + this.len;
    const room = this.ringSize - 1;
    for (;;) {
      let progressed = false;
      if (this.nextPitch - this.emitted < room && this.pitchReady(this.nextPitch, end)) {
        this.analyseFrame(this.nextPitch++);
        progressed = true;
      }
      // At the end, intensity windows are clipped, for the frames that have a pitch frame.
      if (
        this.nextDb - this.emitted < room &&
        (this.dbReady(this.nextDb, end) || (atEnd && this.nextDb < this.nextPitch))
      ) {
        const slot = this.nextDb % this.ringSize;
        this.db[slot] = this.win.frameDb(this.buf, this.len, this.centre0(this.nextDb) - this.base);
        this.nextDb++;
        progressed = true;
      }
      // Frame k is decided from the best path ending at k + lag (or at the last frame, at the end),
      // so the output does not depend on how the samples were split into blocks.
      const last = this.nextPitch - 1;
      while (this.emitted < this.nextDb && this.emitted + this.lag <= last)
        out.push(this.decide(this.emitted, this.emitted + this.lag));
      if (atEnd && !progressed)
        while (this.emitted <= last && this.emitted < this.nextDb) out.push(this.decide(this.emitted, last));
      if (!progressed) break;
    }
    return out;
  }

  private analyseFrame(k: number): void {
    const slot = k % this.ringSize;
    const b = slot * this.mc;
    const peak = this.fixedPeak ?? this.peak;
    const l0 = this.left0(k);
    const p = this.pitch;
    let n = 1;
    this.freq[b] = 0;
    this.str[b] = 0;
    let intensity = 0;
    if (l0 + 1 - Math.max(p.halfWindow, p.nsampPeriod) >= 0) {
      n = p.analyse(this.buf, l0 - this.base, peak, this.freq, this.str, b);
      intensity = p.lastIntensity;
    }
    this.count[slot] = n;
    // Viterbi step.
    const s = this.scores;
    const d = this.delta;
    if (k === 0) {
      for (let j = 0; j < n; j++) d[b + j] = s.local(this.freq[b + j], this.str[b + j], intensity);
      return;
    }
    const ps = (k - 1) % this.ringSize;
    const pb = ps * this.mc;
    const np = this.count[ps];
    let best = Number.NEGATIVE_INFINITY;
    for (let j = 0; j < n; j++) {
      const f2 = this.freq[b + j];
      const local = s.local(f2, this.str[b + j], intensity);
      let m = Number.NEGATIVE_INFINITY;
      let place = 0;
      for (let i = 0; i < np; i++) {
        const v = d[pb + i] - s.transition(this.freq[pb + i], f2) + local;
        if (v > m) {
          m = v;
          place = i;
        }
      }
      d[b + j] = m;
      this.psi[b + j] = place;
      if (m > best) best = m;
    }
    // Keep the scores bounded over long streams (argmaxes do not change).
    for (let j = 0; j < n; j++) d[b + j] -= best;
  }

  /** Frame `k`'s values from the best path ending at frame `head` (head - k <= lag). */
  private decide(k: number, head: number): StreamFrame {
    const hb = (head % this.ringSize) * this.mc;
    const n = this.count[head % this.ringSize];
    let place = 0;
    for (let j = 1; j < n; j++) if (this.delta[hb + j] > this.delta[hb + place]) place = j;
    for (let t = head; t > k; t--) place = this.psi[(t % this.ringSize) * this.mc + place];
    const slot = k % this.ringSize;
    const f = this.freq[slot * this.mc + place];
    const voiced = this.scores.voiced(f);
    this.emitted = k + 1;
    return {
      index: k,
      time: this.time(k),
      f0: voiced ? f : 0,
      strength: voiced ? this.str[slot * this.mc + place] : 0,
      db: this.db[slot],
    };
  }
}

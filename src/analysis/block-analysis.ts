import { FPS } from '../core/streams.ts';
import {
  type AnalysisSettings,
  type AudioAnalysis,
  analysisSettings,
  dbToGrid,
  type FeatureOptions,
  pitchToGrid,
} from './features.ts';
import { shortTermGrid } from './frame-grid.ts';
import { IntensityWindow } from './praat-intensity.ts';
import {
  allocatePitchCandidates,
  type PitchCandidates,
  PitchFrameAnalyser,
  pitchTrackFromCandidates,
} from './praat-pitch.ts';

/**
 * The offline analysis (features.ts analyseAudio) of a sound that arrives in blocks of mono samples,
 * in memory proportional to the block and the frame count, not to the samples: for long recordings
 * read from disk (src/analysis/node/analyse-audio-file.ts). The result equals analyseAudio's bit for bit
 * (tests/analysis/block-analysis.test.ts): every Praat frame is computed by the same code on the same
 * samples, indexed relative to a sliding buffer, and the path finder runs once over all frames'
 * candidates at the end. The sound's length and its global peak (Praat's silence reference, which
 * needs the whole sound: GlobalPeakScan, a first pass) must be known up front.
 * Sounds too short for one pitch or one intensity frame are not handled here (analyseAudio's special
 * cases need the whole sound; they are tiny).
 */
export class BlockAnalysis {
  readonly fs: number;
  readonly nSamples: number;
  private readonly fps: number;
  private readonly pitch: PitchFrameAnalyser;
  private readonly win: IntensityWindow;
  private readonly candidates: PitchCandidates;
  private readonly pitchT1: number;
  private readonly dbT1: number;
  private readonly db: Float64Array;
  private readonly globalPeak: number;
  private readonly dx: number;
  private readonly settings: AnalysisSettings;
  // buf[i - base] holds absolute sample i, for i in [base, base + len).
  private buf = new Float64Array(1 << 16);
  private base = 0;
  private len = 0;
  private nextPitch = 0;
  private nextDb = 0;

  constructor(fs: number, nSamples: number, globalPeak: number, options: FeatureOptions = {}) {
    this.fs = fs;
    this.nSamples = nSamples;
    this.globalPeak = globalPeak;
    this.fps = options.fps ?? FPS;
    if (!(this.fps > 0)) throw new RangeError(`fps must be > 0, got ${this.fps}`);
    const dt = 1 / this.fps;
    this.dx = 1 / fs;
    // The settings of analyseAudio.
    this.settings = analysisSettings(options);
    this.pitch = new PitchFrameAnalyser(fs, this.settings.pitch);
    this.win = new IntensityWindow(fs, this.settings.intensity);
    const pg = shortTermGrid(nSamples, fs, this.pitch.windowDuration, dt);
    const ig = shortTermGrid(nSamples, fs, this.win.windowDuration, dt);
    if (pg.nFrames === 0 || ig.nFrames === 0)
      throw new RangeError(`${nSamples} samples are too few for one analysis frame: use analyseAudio`);
    this.pitchT1 = pg.t1;
    this.dbT1 = ig.t1;
    this.candidates = allocatePitchCandidates(pg.nFrames, this.pitch.maxCandidates);
    this.db = new Float64Array(ig.nFrames);
  }

  /** 0-based sample left of pitch frame k's centre (praat-pitch.ts analysePitchFrames). */
  private left0(k: number): number {
    const t = this.pitchT1 + k * this.pitch.params.timeStep;
    return Math.floor((t - 0.5 * this.dx) / this.dx + 1) - 1;
  }

  /** Intensity frame k's centre sample (praat-intensity.ts praatIntensity). */
  private centre0(k: number): number {
    const t = this.dbT1 + k * this.win.params.timeStep;
    return Math.round((t - 0.5 * this.dx) / this.dx + 1) - 1;
  }

  private pitchSpan(k: number): [number, number] {
    const reach = Math.max(this.pitch.nsampPeriod, this.pitch.halfWindow);
    const l = this.left0(k);
    return [l + 1 - reach, l + reach];
  }

  private dbSpan(k: number): [number, number] {
    const c = this.centre0(k);
    return [Math.max(0, c - this.win.half), Math.min(this.nSamples - 1, c + this.win.half)];
  }

  /** The next consecutive samples of the (mono, double) sound. */
  push(block: Float64Array): void {
    if (this.base + this.len + block.length > this.nSamples)
      throw new RangeError(`more than the ${this.nSamples} samples announced`);
    this.dropUnneeded();
    if (this.len + block.length > this.buf.length) {
      const bigger = new Float64Array(Math.max(2 * this.buf.length, this.len + block.length));
      bigger.set(this.buf.subarray(0, this.len));
      this.buf = bigger;
    }
    this.buf.set(block, this.len);
    this.len += block.length;
    this.analyseReady();
  }

  private dropUnneeded(): void {
    const c = this.candidates;
    let keep = this.base + this.len;
    if (this.nextPitch < c.nFrames) keep = Math.min(keep, this.pitchSpan(this.nextPitch)[0]);
    if (this.nextDb < this.db.length) keep = Math.min(keep, this.dbSpan(this.nextDb)[0]);
    if (keep <= this.base) return;
    this.buf.copyWithin(0, keep - this.base, this.len);
    this.len -= keep - this.base;
    this.base = keep;
  }

  private analyseReady(): void {
    const end = this.base + this.len;
    const c = this.candidates;
    const mc = c.maxCandidates;
    while (this.nextPitch < c.nFrames && this.pitchSpan(this.nextPitch)[1] < end) {
      const k = this.nextPitch++;
      c.count[k] = this.pitch.analyse(
        this.buf,
        this.left0(k) - this.base,
        this.globalPeak,
        c.frequency,
        c.strength,
        k * mc,
      );
      c.intensity[k] = this.pitch.lastIntensity;
    }
    while (this.nextDb < this.db.length && this.dbSpan(this.nextDb)[1] < end) {
      const k = this.nextDb++;
      // The window is clipped at the sound's ends only, as in the whole-sound pass: the buffer holds
      // all of the frame's samples, and its end is the sound's end exactly when the sound ends there.
      const c0 = this.centre0(k) - this.base;
      const n = Math.min(this.len, this.nSamples - this.base);
      this.db[k] = this.win.frameDb(this.buf, n, c0);
    }
  }

  /**
   * After the last sample: the path finder over all frames, and the motion-grid features. `mono` is
   * what the result carries as its signal (the caller kept it, or did not: then null).
   */
  finish<M extends Float64Array | null>(mono: M): Omit<AudioAnalysis, 'mono'> & { mono: M } {
    if (this.base + this.len !== this.nSamples)
      throw new RangeError(`${this.base + this.len} of ${this.nSamples} samples pushed`);
    const c = this.candidates;
    const p = this.pitch;
    const dt = 1 / this.fps;
    const pitch = pitchTrackFromCandidates(c, this.pitchT1, dt, p.params, p.ceiling);
    const intensity = { t1: this.dbT1, dt, nFrames: this.db.length, db: this.db };
    const nMotion = Math.max(0, Math.round((this.nSamples / this.fs) * this.fps));
    return {
      sampleRate: this.fs,
      duration: this.nSamples / this.fs,
      pitch,
      intensity,
      features: {
        fps: this.fps,
        pitchHz: pitchToGrid(pitch, nMotion, this.fps),
        energyDb: dbToGrid(intensity, nMotion, this.fps),
      },
      mono,
      settings: this.settings,
    };
  }
}

/**
 * praat-pitch.ts globalPeakOf (max |x - mean|) over a sound that arrives in blocks, in two passes:
 * every block through `addToMean`, then every block again through `addToPeak`. The mean is summed in
 * the same four interleaved parts by absolute index, so the result is identical.
 */
export class GlobalPeakScan {
  private readonly s = [0, 0, 0, 0];
  private seen = 0;
  private m = Number.NaN;
  peak = 0;

  constructor(readonly nSamples: number) {}

  addToMean(block: Float64Array): void {
    const whole = this.nSamples - (this.nSamples % 4);
    const s = this.s;
    for (let j = 0; j < block.length; j++) {
      const i = this.seen + j;
      s[i < whole ? i & 3 : 0] += block[j];
    }
    this.seen += block.length;
  }

  get mean(): number {
    if (Number.isNaN(this.m)) {
      const s = this.s;
      this.m = (s[0] + s[1] + (s[2] + s[3])) / this.nSamples;
    }
    return this.m;
  }

  addToPeak(block: Float64Array): void {
    const mean = this.mean;
    let peak = this.peak;
    for (let j = 0; j < block.length; j++) {
      const v = Math.abs(block[j] - mean);
      if (v > peak) peak = v;
    }
    this.peak = peak;
  }
}

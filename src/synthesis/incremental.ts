/**
 * Synthesis frame by frame, for phones decided on line (live microphone): the same generators, samplers
 * and audio context as synthesize.ts, stepped one frame at a time. Each push gives one frame's generator
 * key and its pitch and energy; the states of that frame are drawn at once (carried bundles: from the
 * previous frame's states with this generator's transitions, as synthesize.ts does across a phone
 * boundary; restart bundles: from the state nearest the last value at a new phone), and a frame's angles
 * come out when the smoothing has the `2 * smoothHalf` frames after it.
 *
 * Differences from synthesize.ts, by design (the future is unknown):
 * - the shake and the sway are smoothed by two centred 5-frame means (a `smoothHalf` option narrows
 *   them) instead of synthesize()'s monotone cubic through each run's centre and zero-phase low-pass
 *   (the centre of a run is known only when the run ends, and a backward pass needs the whole take);
 * - without sway chains the generators' mean postures are followed by a one-pole low-pass of the
 *   posture window's time constant instead of the centred moving average;
 * - the random draws come in another order (one segment's Rng per decided phone, stepped per frame),
 *   so a seed gives another take than synthesize() gives for the same phones; the distribution is the same.
 */
import { FormatError } from '../core/errors.ts';
import { Rng } from '../core/prng.ts';
import { FPS, N_STREAMS } from '../core/streams.ts';
import { type Bundle, resolveGenerator } from '../models/bundle.ts';
import { CONTEXT_DIM, contextFeatures } from '../models/context-features.ts';
import { type SamplerChain, sampleChainInto, samplerChains } from '../models/chain-sampler.ts';
import {
  compiledSampler,
  type KindSampler,
  kindParams,
  type ModelKind,
  modelKind,
} from '../models/kinds/index.ts';
import { checkedGain, nearestState } from './synthesize.ts';

/**
 * Default half-width of each of the two centred means that smooth the output (a causal stream cannot run
 * the backward pass of synthesize()'s zero-phase filter): 2 gives a 9-frame triangle and 4 frames of
 * look-ahead.
 */
export const SMOOTH_HALF = 2;

export interface IncrementalOptions {
  model: string;
  seed: number;
  expressiveness?: number;
  /**
   * Half-width of each of the two centred means (default SMOOTH_HALF = 2: a 9-frame triangle, 4 frames
   * of look-ahead; 1 gives a 5-frame triangle and 2 frames, 16 ms less lag).
   */
  smoothHalf?: number;
}

/** One synthesized frame: the 6 angles (degrees, streams.ts order). */
export interface IncrementalFrame {
  index: number;
  angles: Float64Array;
}

/** Pitch and energy rows kept for phi (the lag plus the deltas' reach). */
const CONTEXT_KEEP = 8;

export class IncrementalSynthesizer {
  readonly fps: number;
  /** Frames between a push and the frame it completes (the smoothing's look-ahead). */
  readonly lookahead: number;
  private readonly half: number;
  private readonly bundle: Bundle;
  private readonly kind: ModelKind<unknown>;
  private readonly gain: number;
  private readonly root: Rng;
  private readonly carried: boolean;
  private readonly lag: number;
  /** Generator keys of the last phoneLagFrames + 1 frames: frame t uses the key pushed at t - phoneLag. */
  private readonly keyRing: string[];
  private readonly rest: number[];
  private readonly hasSway: boolean;
  private readonly postureK: number;
  // Input history for phi: f0 / dB of the last frames (ring by frame index).
  private readonly histF0: Float64Array;
  private readonly histDb: Float64Array;
  private readonly ringN: number;
  private t = 0;
  private key: string | null = null;
  private segment = -1;
  private rng: Rng | null = null;
  private sampler: KindSampler | null = null;
  private swayChains: SamplerChain[] | null = null;
  private swayRngs: Rng[] = [];
  private entryPosture: number[] = [];
  // Two-frame scratch the samplers draw into: [previous, current].
  private readonly states: Int32Array[];
  private readonly swayStates: Int32Array[];
  private readonly phi = new Float64Array(2 * CONTEXT_DIM);
  private readonly init = new Int32Array(N_STREAMS);
  private lastMean = new Float64Array(N_STREAMS);
  private lastDir = new Float64Array(N_STREAMS);
  private posture = new Float64Array(N_STREAMS);
  // Raw (unsmoothed) shake + posture-band values of the last frames, for the two centred means.
  private readonly raw: Float64Array[];
  private readonly rawSway: Float64Array[];
  private readonly win: number;

  constructor(bundle: Bundle, options: IncrementalOptions) {
    this.bundle = bundle;
    this.fps = bundle.fps ?? FPS;
    this.kind = modelKind(options.model);
    this.gain = checkedGain(options);
    this.half = Math.max(0, Math.floor(options.smoothHalf ?? SMOOTH_HALF));
    this.lookahead = 2 * this.half;
    this.win = 4 * this.half + 1;
    this.root = new Rng(options.seed);
    this.carried = bundle.chainState === 'carried';
    this.lag = bundle.features.lagFrames ?? 0;
    this.keyRing = new Array<string>((bundle.features.phoneLagFrames ?? 0) + 1).fill('sil');
    const sil = resolveGenerator(bundle, 'sil').entry;
    this.rest = sil.posture ?? new Array<number>(N_STREAMS).fill(0);
    this.hasSway = this.carried && !!sil.sway;
    this.posture = Float64Array.from(this.rest);
    // The posture window (frames) as a one-pole time constant: the same delay as half the window.
    this.postureK = 1 - Math.exp(-2 / Math.max(1, bundle.postureWindow));
    this.ringN = this.lag + CONTEXT_KEEP;
    this.histF0 = new Float64Array(this.ringN);
    this.histDb = new Float64Array(this.ringN).fill(Number.NEGATIVE_INFINITY);
    this.states = Array.from({ length: N_STREAMS }, () => new Int32Array(2));
    this.swayStates = Array.from({ length: N_STREAMS }, () => new Int32Array(2));
    this.raw = Array.from({ length: N_STREAMS }, () => new Float64Array(this.win));
    this.rawSway = Array.from({ length: N_STREAMS }, () => new Float64Array(this.win));
  }

  /** Frames pushed so far. */
  get frames(): number {
    return this.t;
  }

  /**
   * One frame: its generator key (phonemes.ts generatorKey) and its pitch (Hz, 0 unvoiced) and energy (dB).
   * Returns the frame that became final (index - lookahead), or null during the first frames.
   */
  push(key: string, f0: number, db: number): IncrementalFrame | null {
    const t = this.t;
    const r = t % this.ringN;
    this.histF0[r] = f0;
    this.histDb[r] = db;
    this.phiRow(t);
    // With a phone lag the generator of frame t is that of the phone at t - lag (silence before).
    const kn = this.keyRing.length;
    this.keyRing[t % kn] = key;
    const used = kn === 1 ? key : t >= kn - 1 ? this.keyRing[(t - kn + 1) % kn] : 'sil';
    const restarted = used !== this.key && this.startSegment(used, t);
    const s = this.sampler!;
    const first = t === 0;
    if (first) s.sample(this.phi, CONTEXT_DIM, 1, 1, this.rng!, null, this.states);
    else if (!restarted) {
      for (let c = 0; c < N_STREAMS; c++) this.init[c] = this.states[c][1];
      s.sample(this.phi, CONTEXT_DIM, 0, 2, this.rng!, this.init, this.states);
    }
    const w = t % this.win;
    for (let c = 0; c < N_STREAMS; c++) {
      const m = s.means[c][this.states[c][1]];
      if (m !== this.lastMean[c]) this.lastDir[c] = Math.sign(m - this.lastMean[c]);
      this.lastMean[c] = m;
      this.raw[c][w] = m;
    }
    if (this.hasSway) {
      const chains = this.swayChains!;
      for (let c = 0; c < N_STREAMS; c++) {
        const st = this.swayStates[c];
        if (first) sampleChainInto(chains[c], this.phi, CONTEXT_DIM, 1, this.swayRngs[c], null, st, 1);
        else sampleChainInto(chains[c], this.phi, CONTEXT_DIM, 2, this.swayRngs[c], st[1], st, 0);
        this.rawSway[c][w] = chains[c].means[st[1]];
      }
    } else {
      for (let c = 0; c < N_STREAMS; c++) {
        this.posture[c] += this.postureK * ((this.entryPosture[c] ?? 0) - this.posture[c]);
        this.rawSway[c][w] = this.posture[c];
      }
    }
    this.t++;
    const out = t - this.lookahead;
    return out >= 0 ? this.frameAt(out) : null;
  }

  /** The frames still waiting for look-ahead, completed as if the last frame went on (end of the stream). */
  flush(): IncrementalFrame[] {
    const out: IncrementalFrame[] = [];
    const last = this.t - 1;
    for (let k = Math.max(0, this.t - this.lookahead); k <= last; k++) out.push(this.frameAt(k, last));
    return out;
  }

  /** Switches to key's generator; true when the state was set to the nearest one (restart bundles). */
  private startSegment(key: string, t: number): boolean {
    this.key = key;
    this.segment++;
    const { entry } = resolveGenerator(this.bundle, key);
    let used = this.kind;
    let params = kindParams(used, entry);
    while (params === null && used.fallback) {
      used = modelKind(used.fallback);
      params = kindParams(used, entry);
    }
    if (params === null)
      throw new FormatError('bundle', `generators[${JSON.stringify(key)}].${used.id}`, 'a model');
    const sampler = compiledSampler(used, params as object);
    this.rng = this.root.fork(`segment:${this.segment}`);
    this.entryPosture = entry.posture ?? [];
    if (this.hasSway) {
      this.swayChains = samplerChains(entry.sway![this.kind.sway].chains);
      this.swayRngs = Array.from({ length: N_STREAMS }, (_, c) => this.rng!.fork(`sway:${c}`));
    }
    // Restart bundles (the paper): a new phone starts from the state nearest the last value.
    this.sampler = sampler;
    if (this.carried || t === 0) return false;
    for (let c = 0; c < N_STREAMS; c++)
      this.states[c][1] = nearestState(sampler.means[c], this.lastMean[c], this.lastDir[c]);
    return true;
  }

  /** phi of frame t into row 1 of the scratch (row 0: frame t - 1, for the samplers' two-frame draws). */
  private phiRow(t: number): void {
    const usesContext = this.kind.usesContext;
    this.phi.fill(0);
    this.phi[0] = 1;
    this.phi[CONTEXT_DIM] = 1;
    if (!usesContext) return;
    // Frame t reads the audio lag frames earlier (synthesize.ts, context-features.ts delayContext);
    // its deltas reach 2 frames on either side, all already pushed.
    const k = t - this.lag;
    if (k < 0) return;
    const a = Math.max(0, k - 2);
    const b = Math.min(t, k + 2);
    const n = b - a + 1;
    const pitchHz = new Float64Array(n);
    const energyDb = new Float64Array(n);
    for (let i = 0; i < n; i++) {
      const r = (a + i) % this.ringN;
      pitchHz[i] = this.histF0[r];
      energyDb[i] = this.histDb[r];
    }
    const row = contextFeatures(
      { fps: this.fps, pitchHz, energyDb },
      this.bundle.features.normalization,
      k - a,
      k - a + 1,
    );
    this.phi.set(row, CONTEXT_DIM);
  }

  /** Angles of frame k: two centred means over the raw values (frames after `last` clamped to it). */
  private frameAt(k: number, last = this.t - 1): IncrementalFrame {
    const angles = new Float64Array(N_STREAMS);
    for (let c = 0; c < N_STREAMS; c++) {
      const v = this.twoMeans(this.raw[c], k, last) + this.twoMeans(this.rawSway[c], k, last);
      const withSway = this.hasSway ? v + this.rest[c] : v;
      angles[c] = this.gain === 1 ? withSway : this.rest[c] + this.gain * (withSway - this.rest[c]);
    }
    return { index: k, angles };
  }

  private twoMeans(x: Float64Array, k: number, last: number): number {
    const h = this.half;
    const n = this.win;
    const at = (j: number) => x[Math.min(last, Math.max(0, j)) % n];
    // Mean of means, each window shrinking at the start (a constant stays exact).
    let sum = 0;
    let count = 0;
    for (let i = k - h; i <= k + h; i++) {
      if (i < 0) continue;
      let s = 0;
      let m = 0;
      for (let j = i - h; j <= i + h; j++) {
        if (j < 0) continue;
        s += at(j);
        m++;
      }
      sum += s / m;
      count++;
    }
    return sum / count;
  }
}

/**
 * Live laughter from a microphone (any MediaStream), frame by frame: the capture worklet hands every
 * 128-sample block to the streaming laugh (src/synthesis/streaming-laugh.ts: each 125 fps frame's
 * phone decided with a bounded look-ahead, its motion and face synthesized at once), and every
 * target.update() puts the newest finished frame on the avatar. The same pipeline as the demo's live
 * mode (which runs it in a worker); here it runs on the page.
 */
import type { ModelType } from '../models/bundle.ts';
import { StreamingLaugh } from '../synthesis/streaming-laugh.ts';
import { type Capture, type CapturedBlock, startCapture } from './capture-worklet.ts';
import type { Laughter } from './laughter.ts';
import { LivePose } from './live-pose.ts';
import type { LaughTarget } from './target.ts';

const FPS = 125;

export interface MicrophoneOptions {
  model?: ModelType;
  seed?: number;
  /** The motion's gain around the rest pose; default 1. */
  expressiveness?: number;
  /** Called about twice a second with the compute time of the last block (s) and the measured lag (s). */
  onUpdate?: (info: { processing: number; latency: number; windows: number }) => void;
  onError?: (e: Error) => void;
}

export class MicrophoneLaugh {
  readonly ctx: AudioContext;
  private readonly laughter: Laughter;
  private readonly target: LaughTarget;
  private readonly options: MicrophoneOptions;
  private capture: Capture | null = null;
  private engine: StreamingLaugh | null = null;
  private pose: LivePose | null = null;
  private originalUpdate: ((delta: number) => void) | null = null;
  // Arrival times (performance.now()) of the recent blocks, by their first sample.
  private readonly blockStart = new Float64Array(512);
  private readonly blockArrival = new Float64Array(512);
  private blocks = 0;
  private pushed = 0;
  private latest: { angles: Float64Array; face: Float32Array; arrival: number } | null = null;
  private latestShown = true;
  private readonly lags: number[] = [];
  /** Seconds from a frame's sound reaching the page to the update that put it on the avatar (median of the last 120). */
  latency = Number.NaN;
  /** Frames synthesized so far. */
  frames = 0;
  /** Half-second stretches of live motion delivered so far (frames / 62.5). */
  windows = 0;
  running = false;

  constructor(ctx: AudioContext, laughter: Laughter, target: LaughTarget, options: MicrophoneOptions = {}) {
    this.ctx = ctx;
    this.laughter = laughter;
    this.target = target;
    this.options = options;
  }

  /** Starts listening to `stream` (e.g. getUserMedia({ audio: true })). */
  async start(stream: MediaStream): Promise<void> {
    if (this.running) return;
    if (this.ctx.state === 'suspended') await this.ctx.resume();
    const phoneModel = await this.laughter.phoneModel();
    this.engine = new StreamingLaugh(this.laughter.bundle, phoneModel, this.ctx.sampleRate, {
      model: this.options.model ?? 'ctplhmm',
      seed: this.options.seed ?? 1,
      expressiveness: this.options.expressiveness,
    });
    this.pose = new LivePose(this.target.rig);
    this.capture = await startCapture(this.ctx, stream);
    this.capture.node.port.onmessage = (e: MessageEvent<CapturedBlock>) => this.block(e.data.samples);
    this.running = true;
    const update = this.target.update.bind(this.target);
    this.originalUpdate = this.target.update;
    this.target.update = (delta: number) => {
      update(delta);
      this.show();
    };
  }

  stop(): void {
    if (!this.running) return;
    this.running = false;
    this.capture?.stop();
    this.capture = null;
    this.pose?.reset();
    if (this.originalUpdate) this.target.update = this.originalUpdate;
  }

  private block(samples: Float32Array): void {
    const engine = this.engine;
    if (!this.running || !engine) return;
    const slot = this.blocks++ % this.blockStart.length;
    this.blockStart[slot] = this.pushed;
    this.blockArrival[slot] = performance.now();
    this.pushed += samples.length;
    const t0 = performance.now();
    engine.push(samples).then(
      (frames) => {
        if (!this.running || frames.length === 0) return;
        const f = frames[frames.length - 1];
        this.latest = {
          angles: f.angles,
          face: f.face,
          arrival: this.arrivalOf(Math.round(f.time * this.ctx.sampleRate)),
        };
        this.latestShown = false;
        const before = Math.floor(this.frames / (FPS / 2));
        this.frames += frames.length;
        this.windows = Math.floor(this.frames / (FPS / 2));
        if (this.windows > before)
          this.options.onUpdate?.({
            processing: (performance.now() - t0) / 1000,
            latency: this.latency,
            windows: this.windows,
          });
      },
      (e: Error) => {
        this.options.onError?.(e);
        this.stop();
      },
    );
  }

  private arrivalOf(s: number): number {
    const n = Math.min(this.blocks, this.blockStart.length);
    for (let i = 1; i <= n; i++) {
      const slot = (this.blocks - i) % this.blockStart.length;
      if (this.blockStart[slot] <= s) return this.blockArrival[slot];
    }
    return this.blockArrival[(this.blocks - n) % this.blockStart.length];
  }

  /** After the mixer: the newest frame on the avatar (it overrides the laugh bones, the user's other clips play on). */
  private show(): void {
    const f = this.latest;
    if (!f || !this.pose) return;
    this.pose.apply(f.angles, f.face);
    if (this.latestShown) return;
    this.latestShown = true;
    this.lags.push((performance.now() - f.arrival) / 1000);
    if (this.lags.length > 120) this.lags.shift();
    const sorted = [...this.lags].sort((a, b) => a - b);
    this.latency = sorted[sorted.length >> 1];
  }
}

import { PHONES } from '../core/phonemes.ts';
import { type Capture, startCapture } from '../three/capture-worklet.ts';
import { LivePose } from '../three/live-pose.ts';
import type { Rig } from '../render/rig.ts';
import { type FromLiveWorker, LIVE_FIELDS, LIVE_HEAD, type ToLiveWorker } from './live-messages.ts';
import type { ModelChoice } from './pipeline-messages.ts';

/**
 * Live mode: the character laughs along with the microphone, frame by frame. The capture worklet
 * hands every 128-sample block to the live worker (live.worker.ts), which decides each 125 fps frame's
 * phone with a bounded look-ahead and synthesizes its motion and face at once; the page puts the newest
 * finished frame on the figure at every animation frame and measures, for the frame it shows, the time
 * from its sound reaching the page (the capture worklet's post of its block, with the time the block
 * waited for the busy worker) to the end of the render that
 * shows it: the lag printed on the page.
 */
export interface LiveOptions {
  model: ModelChoice;
  seed: number;
  /** The motion's gain (the page's slider); default 1. */
  expressiveness?: number;
  /** The figure the frames go on (called again when the page swaps figures). */
  rig: () => Rig;
  onStatus: (text: string) => void;
}

/** A shown frame: its index, the phone, and how long after its sound the render finished (ms). */
export interface ShownFrame {
  index: number;
  phone: string;
  /** Its sound reaching the page (the worklet's post) -> end of the render that showed it. */
  lagMs: number;
  /** The same on the audio clock: context time after the render minus the sound's context time. */
  contextLagMs: number;
  /** The torso pitch and jaw it showed. */
  torsoPitch: number;
  jaw: number;
}

const LAG_WINDOW = 120;

export class LiveSession {
  /** The page's audio context, made on first need (see AudioClockedPlayer). */
  private readonly audio: () => AudioContext;
  private worker: Worker | null = null;
  private stream: MediaStream | null = null;
  private capture: Capture | null = null;
  private pose: LivePose | null = null;
  private rigOf: (() => Rig) | null = null;
  private opts: LiveOptions | null = null;
  /** The newest finished frame (LIVE_FIELDS numbers), and whether it is shown yet. */
  private latest: Float64Array | null = null;
  private latestShown = true;
  private describe = (): string => '';
  running = false;
  /** Frames received from the worker (for tests). */
  frames = 0;
  /** Microphone level, dBFS over the last 150 ms. */
  levelDb = Number.NEGATIVE_INFINITY;
  /** The worker's figure: decision and synthesis look-ahead, seconds. */
  pipelineSeconds = 0;
  /** Median of the lag of the last shown frames (ms), NaN before any. */
  lagMs = Number.NaN;
  /**
   * The same on the audio clock (ms): it also counts where a sample sat in the audio thread's render
   * burst before the worklet saw it, so it reads a little more.
   */
  contextLagMs = Number.NaN;
  private shownCount = 0;
  /** The last shown frames (for tests and the bench), newest last. */
  readonly shown: ShownFrame[] = [];
  /** Worker time per block (ms), the last one. */
  computeMs = 0;
  /** Input latency the browser reports for the microphone track (s), if it does. */
  inputLatency: number | null = null;

  constructor(audio: () => AudioContext) {
    this.audio = audio;
  }

  private get ctx(): AudioContext {
    return this.audio();
  }

  supported(): boolean {
    return !!navigator.mediaDevices?.getUserMedia && typeof AudioWorkletNode !== 'undefined';
  }

  async start(opts: LiveOptions): Promise<void> {
    this.opts = opts;
    this.rigOf = opts.rig;
    this.pose = new LivePose(opts.rig());
    if (this.ctx.state === 'suspended') await this.ctx.resume();
    this.stream = await navigator.mediaDevices.getUserMedia({
      audio: { echoCancellation: false, noiseSuppression: false, autoGainControl: false },
    });
    const settings = this.stream.getAudioTracks()[0]?.getSettings() as MediaTrackSettings & {
      latency?: number;
    };
    this.inputLatency = typeof settings?.latency === 'number' ? settings.latency : null;
    this.worker = new Worker(new URL('./live.worker.ts', import.meta.url), { type: 'module' });
    const channel = new MessageChannel();
    const ready = new Promise<FromLiveWorker & { type: 'ready' }>((resolve, reject) => {
      this.worker!.onmessage = (e: MessageEvent<FromLiveWorker>) => {
        const m = e.data;
        if (m.type === 'ready') resolve(m);
        else if (m.type === 'error') {
          reject(new Error(m.message));
          opts.onStatus(`Live: ${m.message}`);
        } else this.receive(m.data, m.level, m.computeMs);
      };
    });
    const start: ToLiveWorker = {
      type: 'start',
      port: channel.port2,
      sampleRate: this.ctx.sampleRate,
      model: opts.model,
      seed: opts.seed,
      expressiveness: opts.expressiveness ?? 1,
    };
    this.worker.postMessage(start, [channel.port2]);
    let info: FromLiveWorker & { type: 'ready' };
    try {
      info = await ready;
    } catch (e) {
      this.stop();
      throw e;
    }
    this.pipelineSeconds = info.latencySeconds;
    this.capture = await startCapture(this.ctx, this.stream, channel.port1);
    this.running = true;
    this.frames = 0;
    this.shown.length = 0;
    this.shownCount = 0;
    this.lagMs = Number.NaN;
    this.contextLagMs = Number.NaN;
    const what = info.motion ? `${opts.model.toUpperCase()} motion and face` : 'face only';
    const why = info.note ? ` (${info.note})` : '';
    this.describe = () => {
      const known = Number.isFinite(this.lagMs);
      const lag = known ? `${Math.round(this.lagMs)} ms` : 'measuring';
      const input = this.inputLatency
        ? ` + ${Math.round(this.inputLatency * 1000)} ms the browser's input latency`
        : '';
      const clock = known ? ` (${Math.round(this.contextLagMs)} ms on the audio clock)` : '';
      return `Live: ${what}, ${lag} behind the microphone${input}${clock}${why}.`;
    };
    opts.onStatus(this.describe());
  }

  stop(): void {
    this.running = false;
    this.worker?.postMessage({ type: 'stop' } satisfies ToLiveWorker);
    this.worker?.terminate();
    this.worker = null;
    this.capture?.stop();
    this.capture = null;
    for (const t of this.stream?.getTracks() ?? []) t.stop();
    this.stream = null;
    this.pose?.reset();
    this.latest = null;
  }

  /** The status line: what runs and the measured lag. */
  status(): string {
    return this.describe();
  }

  /** The figure changed (a new avatar): the frames go on its rig. */
  rebind(): void {
    if (this.rigOf) this.pose = new LivePose(this.rigOf());
  }

  private receive(data: Float64Array, level: number, computeMs: number): void {
    this.levelDb = level;
    this.computeMs = computeMs;
    const n = data.length / LIVE_FIELDS;
    if (n === 0) return;
    this.frames += n;
    this.latest = data.subarray((n - 1) * LIVE_FIELDS, n * LIVE_FIELDS);
    this.latestShown = false;
  }

  /** Before a render: puts the newest finished frame on the figure. True when it changed. */
  tick(): boolean {
    const f = this.latest;
    if (!this.running || !f || !this.pose || this.latestShown) return false;
    this.pose.apply(f.subarray(LIVE_HEAD, LIVE_HEAD + 6), f.subarray(LIVE_HEAD + 6));
    return true;
  }

  /** After the render that showed the newest frame: its lag, end to end. */
  rendered(): void {
    const f = this.latest;
    if (!this.running || !f || this.latestShown) return;
    this.latestShown = true;
    const end = performance.timeOrigin + performance.now();
    this.shown.push({
      index: f[0],
      phone: PHONES[f[5]] ?? '?',
      lagMs: end - f[1],
      contextLagMs: (this.ctx.currentTime - f[2]) * 1000,
      torsoPitch: f[LIVE_HEAD + 3],
      jaw: f[LIVE_HEAD + 6],
    });
    if (this.shown.length > LAG_WINDOW) this.shown.shift();
    const median = (v: number[]) => v.sort((a, b) => a - b)[v.length >> 1];
    this.lagMs = median(this.shown.map((s) => s.lagMs));
    this.contextLagMs = median(this.shown.map((s) => s.contextLagMs));
    // The status follows the measured lag: once it is known, then about every half second.
    this.shownCount++;
    if (this.shownCount === 10 || this.shownCount % 30 === 0) this.opts?.onStatus(this.describe());
  }
}

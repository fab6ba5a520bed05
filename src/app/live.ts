import type * as THREE from 'three';
import type { AudioData, Motion } from '../core/types.ts';
import type { FaceTrack } from '../face/face-shapes.ts';
import type { AudioClockedPlayer } from '../render/audio-clocked-player.ts';
import workletUrl from './capture.worklet.ts?worker&url';
import { decimateTo } from '../analysis/decimate.ts';
import type { PipelineClient } from './pipeline-client.ts';
import type { ModelChoice } from './pipeline-messages.ts';

/**
 * Live mode: the character laughs along with the microphone. Every HOP seconds the last WINDOW
 * seconds of sound go through the same worker pipeline (features, phones, synthesis, face); the new
 * part is appended to a rolling take, cross-faded over the overlap, and shown LATENCY seconds behind
 * the sound (the audio clock again, so the lag is constant).
 */
const HOP = 0.5;
const WINDOW = 1.4;
const FADE = 0.15;
const KEEP = 8;
/** Starting display lag; it then follows the measured processing time (see step()). */
export const LIVE_LATENCY = HOP + 0.35;

export interface LiveOptions {
  model: ModelChoice;
  seed: number;
  /** synthesize()'s gain on the motion (the page's slider); default 1. */
  expressiveness?: number;
  canSynthesize: boolean;
  canTranscribe: boolean;
  /** A new rolling take: show it, return the mixers that play it. */
  onUpdate: (take: { motion: Motion; face: FaceTrack }) => THREE.AnimationMixer[];
  onStatus: (text: string) => void;
}

export class LiveSession {
  private ctx: AudioContext;
  private client: PipelineClient;
  private stream: MediaStream | null = null;
  private node: AudioWorkletNode | null = null;
  private srcNode: MediaStreamAudioSourceNode | null = null;
  private samples: Float32Array = new Float32Array(0);
  private sampleCount = 0;
  /** Audio-clock time of the first captured sample. */
  private t0 = 0;
  private timer: ReturnType<typeof setInterval> | null = null;
  private inFlight = false;
  private chunk = 0;
  /** Rolling take: absolute time of frame 0, motion at 125 fps and face at 60 fps. */
  private offset = 0;
  private motion: Float64Array[] = [];
  private face: Float32Array[] = [];
  private faceNames: FaceTrack['names'] = [];
  private mixers: THREE.AnimationMixer[] = [];
  private opts: LiveOptions | null = null;
  private describe = (): string => '';
  running = false;
  /** Number of windows processed (for tests). */
  updates = 0;
  /** Wall-clock processing time of the last window, seconds. */
  lastProcessing = 0;
  /** Current display lag behind the microphone, seconds. */
  latency = LIVE_LATENCY;

  constructor(ctx: AudioContext, client: PipelineClient) {
    this.ctx = ctx;
    this.client = client;
  }

  supported(): boolean {
    return !!navigator.mediaDevices?.getUserMedia && typeof AudioWorkletNode !== 'undefined';
  }

  async start(opts: LiveOptions): Promise<void> {
    this.opts = opts;
    if (this.ctx.state === 'suspended') await this.ctx.resume();
    this.stream = await navigator.mediaDevices.getUserMedia({
      audio: { echoCancellation: false, noiseSuppression: false, autoGainControl: false },
    });
    await this.ctx.audioWorklet.addModule(workletUrl);
    this.srcNode = this.ctx.createMediaStreamSource(this.stream);
    this.node = new AudioWorkletNode(this.ctx, 'laughmotion-capture');
    this.samples = new Float32Array(Math.ceil(this.ctx.sampleRate * 60));
    this.sampleCount = 0;
    this.motion = [];
    this.face = [];
    this.offset = 0;
    this.chunk = 0;
    this.updates = 0;
    this.latency = LIVE_LATENCY;
    this.node.port.onmessage = (e: MessageEvent<Float32Array>) => {
      if (this.sampleCount === 0) this.t0 = this.ctx.currentTime - e.data.length / this.ctx.sampleRate;
      if (this.sampleCount + e.data.length > this.samples.length) {
        const grown = new Float32Array(this.samples.length * 2);
        grown.set(this.samples.subarray(0, this.sampleCount));
        this.samples = grown;
      }
      this.samples.set(e.data, this.sampleCount);
      this.sampleCount += e.data.length;
    };
    this.srcNode.connect(this.node);
    // The worklet must be pulled: connect through a muted gain (no feedback to the speakers).
    const mute = this.ctx.createGain();
    mute.gain.value = 0;
    this.node.connect(mute).connect(this.ctx.destination);
    this.running = true;
    const what =
      opts.canSynthesize && opts.canTranscribe ? `${opts.model.toUpperCase()} motion and face` : 'face only';
    const why = !opts.canTranscribe
      ? ' (automatic transcription is not in this build, so the body cannot be synthesized live; the face follows your voice)'
      : !opts.canSynthesize
        ? ' (motion synthesis is not in this build)'
        : '';
    this.describe = () => `Live: ${what}, ${this.latency.toFixed(2)} s behind the microphone${why}.`;
    opts.onStatus(this.describe());
    this.timer = setInterval(() => void this.step(), HOP * 1000);
  }

  stop(): void {
    if (!this.running) return;
    this.running = false;
    if (this.timer) clearInterval(this.timer);
    this.timer = null;
    this.node?.disconnect();
    this.srcNode?.disconnect();
    for (const t of this.stream?.getTracks() ?? []) t.stop();
    this.stream = null;
  }

  /** Level of the last 150 ms of microphone, dB re full scale (-Infinity before any sound). */
  level(): number {
    const n = Math.min(this.sampleCount, Math.round(0.15 * this.ctx.sampleRate));
    if (n === 0) return Number.NEGATIVE_INFINITY;
    let ss = 0;
    for (let i = this.sampleCount - n; i < this.sampleCount; i++) ss += this.samples[i] * this.samples[i];
    return 10 * Math.log10(ss / n + 1e-12);
  }

  /** Seconds of microphone captured so far. */
  get captured(): number {
    return this.sampleCount / this.ctx.sampleRate;
  }

  private async step(): Promise<void> {
    if (!this.running || this.inFlight || !this.opts) return;
    const rate = this.ctx.sampleRate;
    const end = this.sampleCount;
    if (end < rate * 0.3) return;
    const start = Math.max(0, end - Math.round(WINDOW * rate));
    const w0 = start / rate;
    const small = decimateTo(this.samples.subarray(start, end), rate);
    const audio: AudioData = { sampleRate: small.rate, channels: [small.samples.slice()] };
    this.inFlight = true;
    const t = performance.now();
    try {
      const o = this.opts;
      const dur = (end - start) / rate;
      let motion: Motion | null = null;
      let face: FaceTrack;
      if (o.canTranscribe) {
        const a = await this.client.analyze(audio, 'microphone');
        if (o.canSynthesize) {
          const r = await this.client.synthesize(
            a.phones,
            a.features,
            o.model,
            (o.seed + this.chunk) >>> 0,
            dur,
            undefined,
            o.expressiveness ?? 1,
          );
          motion = r.motion;
          face = r.face;
        } else face = await this.client.face(a.phones, a.features, o.seed, dur);
      } else {
        const a = await this.client.analyze(audio, 'microphone', []);
        face = await this.client.face([], a.features, (o.seed + this.chunk) >>> 0, dur);
      }
      this.chunk++;
      this.append(w0, motion, face);
      this.lastProcessing = (performance.now() - t) / 1000;
      this.updates++;
      // The take must reach the display time before the next window lands: lag = hop + processing + margin.
      const want = Math.min(2.5, Math.max(LIVE_LATENCY, HOP + this.lastProcessing + 0.15));
      this.latency += (want - this.latency) * (want > this.latency ? 0.7 : 0.2);
      const n = this.motion[0].length;
      const mixers = o.onUpdate({
        motion: { fps: 125, streams: this.motion.map((s) => s.slice(0, n)) },
        face: { fps: 60, names: this.faceNames, values: this.face.map((v) => v.slice()) },
      });
      this.mixers = mixers;
      if (this.updates % 4 === 1) o.onStatus(this.describe());
    } catch (e) {
      this.opts.onStatus(`Live: ${(e as Error).message}`);
    } finally {
      this.inFlight = false;
    }
  }

  /** Appends a window's result (window starts at absolute time w0) with a cross-fade over the overlap. */
  private append(w0: number, motion: Motion | null, face: FaceTrack): void {
    const put = <A extends Float64Array | Float32Array>(
      buf: A[],
      src: ArrayLike<number>[],
      fps: number,
      make: (n: number) => A,
    ): A[] => {
      const have = buf.length > 0 ? buf[0].length : 0;
      const bufEnd = this.offset + have / fps;
      const out: A[] = [];
      for (let c = 0; c < src.length; c++) {
        const s = src[c];
        const srcEndT = w0 + s.length / fps;
        const total = Math.max(have, Math.round((srcEndT - this.offset) * fps));
        const a = make(total);
        if (have > 0) a.set(buf[c].subarray(0, Math.min(have, total)));
        const fadeStart = bufEnd - FADE;
        for (let k = Math.max(0, Math.round((Math.max(w0, fadeStart) - this.offset) * fps)); k < total; k++) {
          const tk = this.offset + k / fps;
          const j = Math.round((tk - w0) * fps);
          if (j < 0 || j >= s.length) continue;
          const wNew = have === 0 || tk >= bufEnd ? 1 : Math.min(1, Math.max(0, (tk - fadeStart) / FADE));
          a[k] = wNew * s[j] + (1 - wNew) * (k < have ? a[k] : s[j]);
        }
        out.push(a);
      }
      return out;
    };
    if (this.motion.length === 0 && this.face.length === 0) this.offset = w0;
    const zero = motion ?? {
      fps: 125,
      streams: Array.from(
        { length: 6 },
        () => new Float64Array(Math.round((face.values[0].length / face.fps) * 125)),
      ),
    };
    this.motion = put(this.motion, zero.streams, 125, (n) => new Float64Array(n));
    this.face = put(this.face, face.values, face.fps, (n) => new Float32Array(n));
    this.faceNames = face.names;
    // Keep the last KEEP seconds only.
    const drop = this.motion[0].length / 125 - KEEP;
    if (drop > 1) {
      const dm = Math.round(drop * 125);
      const df = Math.round(drop * 60);
      this.motion = this.motion.map((s) => s.slice(dm));
      this.face = this.face.map((s) => s.slice(df));
      this.offset += dm / 125;
    }
  }

  /** Drives the rolling take LIVE_LATENCY behind the microphone; returns the take-relative time. */
  tick(_player: AudioClockedPlayer): number {
    const now = this.ctx.currentTime - this.t0 - this.latency;
    const len = this.motion.length > 0 ? this.motion[0].length / 125 : 0;
    const t = Math.min(Math.max(0, now - this.offset), Math.max(0, len - 1e-3));
    for (const m of this.mixers) m.setTime(t);
    return t;
  }
}

/**
 * Live laughter from a microphone (any MediaStream): every HOP seconds the last WINDOW seconds of
 * sound are analysed, transcribed and synthesized; each new stretch is cross-faded into a rolling
 * clip that plays `latency` seconds behind the sound, on the AudioContext clock.
 */
import { decimateTo } from '../analysis/decimate.ts';
import type * as THREE from 'three';
import type { Motion } from '../core/types.ts';
import type { FaceTrack } from '../face/face-shapes.ts';
import type { ModelType } from '../models/bundle.ts';
import type { Laughter } from './laughter.ts';
import { laughClip } from './laughter.ts';
import type { LaughTarget } from './target.ts';

const HOP = 0.5;
const WINDOW = 1.4;
const FADE = 0.15;
const KEEP = 8;
const FPS = 125;

// Inline so that no bundler has to know about worklets: posts the mono mix in ~20 ms blocks.
const CAPTURE_WORKLET = `class C extends AudioWorkletProcessor{constructor(){super();this.b=new Float32Array(1024);this.n=0}
process(i){const c=i[0];if(!c||!c.length)return true;for(let k=0;k<c[0].length;k++){let s=0;for(const x of c)s+=x[k];
this.b[this.n++]=s/c.length;if(this.n===this.b.length){this.port.postMessage(this.b,[this.b.buffer]);this.b=new Float32Array(1024);this.n=0}}return true}}
registerProcessor('laughmotion-mic',C);`;

export interface MicrophoneOptions {
  model?: ModelType;
  seed?: number;
  /** Called after each window with the processing time (s) and the current lag. */
  onUpdate?: (info: { processing: number; latency: number; windows: number }) => void;
  onError?: (e: Error) => void;
}

export class MicrophoneLaugh {
  readonly ctx: AudioContext;
  private readonly laughter: Laughter;
  private readonly target: LaughTarget;
  private readonly options: MicrophoneOptions;
  private node: AudioWorkletNode | null = null;
  private source: MediaStreamAudioSourceNode | null = null;
  private samples = new Float32Array(0);
  private count = 0;
  private t0 = 0;
  private timer: ReturnType<typeof setInterval> | null = null;
  private busy = false;
  private chunk = 0;
  private offset = 0;
  private motion: Float64Array[] = [];
  private face: Float32Array[] = [];
  private faceNames: FaceTrack['names'] = [];
  private action: THREE.AnimationAction | null = null;
  private originalUpdate: ((delta: number) => void) | null = null;
  /** Seconds the motion runs behind the microphone (hop + processing + margin). */
  latency = HOP + 0.35;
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
    await this.laughter.phoneModel();
    const url = URL.createObjectURL(new Blob([CAPTURE_WORKLET], { type: 'text/javascript' }));
    try {
      await this.ctx.audioWorklet.addModule(url);
    } finally {
      URL.revokeObjectURL(url);
    }
    this.source = this.ctx.createMediaStreamSource(stream);
    this.node = new AudioWorkletNode(this.ctx, 'laughmotion-mic');
    this.samples = new Float32Array(Math.ceil(this.ctx.sampleRate * 30));
    this.count = 0;
    this.node.port.onmessage = (e: MessageEvent<Float32Array>) => this.capture(e.data);
    this.source.connect(this.node);
    // A worklet only runs when pulled: through a muted gain, so nothing reaches the speakers.
    const mute = this.ctx.createGain();
    mute.gain.value = 0;
    this.node.connect(mute).connect(this.ctx.destination);
    this.running = true;
    this.timer = setInterval(() => void this.step(), HOP * 1000);
    const update = this.target.update.bind(this.target);
    this.originalUpdate = this.target.update;
    this.target.update = (delta: number) => {
      this.sync();
      update(delta);
    };
  }

  stop(): void {
    if (!this.running) return;
    this.running = false;
    if (this.timer) clearInterval(this.timer);
    this.node?.disconnect();
    this.source?.disconnect();
    this.action?.stop();
    if (this.originalUpdate) this.target.update = this.originalUpdate;
  }

  private capture(block: Float32Array): void {
    if (this.count === 0) this.t0 = this.ctx.currentTime - block.length / this.ctx.sampleRate;
    // Keep the last 30 s: the windows only ever look 1.4 s back.
    if (this.count + block.length > this.samples.length) {
      const keep = Math.round(this.ctx.sampleRate * 5);
      this.samples.copyWithin(0, this.count - keep, this.count);
      this.t0 += (this.count - keep) / this.ctx.sampleRate;
      this.count = keep;
    }
    this.samples.set(block, this.count);
    this.count += block.length;
  }

  private async step(): Promise<void> {
    if (!this.running || this.busy) return;
    const rate = this.ctx.sampleRate;
    const end = this.count;
    if (end < rate * 0.3) return;
    const start = Math.max(0, end - Math.round(WINDOW * rate));
    const w0 = this.t0 + start / rate;
    // As the demo's live mode: down to about 16 kHz, copied because capture goes on while it is analysed.
    const small = decimateTo(this.samples.subarray(start, end), rate);
    this.busy = true;
    const t = performance.now();
    try {
      const laugh = await this.laughter.laughFromAudioData(
        { sampleRate: small.rate, channels: [small.samples.slice()] },
        {
          model: this.options.model ?? 'ctplhmm',
          seed: ((this.options.seed ?? 1) + this.chunk++) >>> 0,
          name: 'microphone',
        },
      );
      this.append(w0, laugh.motion, laugh.face);
      this.windows++;
      const processing = (performance.now() - t) / 1000;
      const want = Math.min(2.5, Math.max(HOP + 0.35, HOP + processing + 0.15));
      this.latency += (want - this.latency) * (want > this.latency ? 0.7 : 0.2);
      this.rebuild();
      this.options.onUpdate?.({ processing, latency: this.latency, windows: this.windows });
    } catch (e) {
      this.options.onError?.(e as Error);
    } finally {
      this.busy = false;
    }
  }

  /** Appends a window's result (starting at audio-clock time w0), cross-faded over the overlap. */
  private append(w0: number, motion: Motion, face: FaceTrack): void {
    const put = <A extends Float64Array | Float32Array>(
      buf: A[],
      src: ArrayLike<number>[],
      fps: number,
      make: (n: number) => A,
    ): A[] => {
      const have = buf.length > 0 ? buf[0].length : 0;
      const bufEnd = this.offset + have / fps;
      return src.map((s, c) => {
        const total = Math.max(have, Math.round((w0 + s.length / fps - this.offset) * fps));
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
        return a;
      });
    };
    if (this.motion.length === 0) this.offset = w0;
    this.motion = put(this.motion, motion.streams, FPS, (n) => new Float64Array(n));
    this.face = put(this.face, face.values, face.fps, (n) => new Float32Array(n));
    this.faceNames = face.names;
    const drop = this.motion[0].length / FPS - KEEP;
    if (drop > 1) {
      const dm = Math.round(drop * FPS);
      this.motion = this.motion.map((s) => s.slice(dm));
      this.face = this.face.map((s) => s.slice(Math.round((dm / FPS) * face.fps)));
      this.offset += dm / FPS;
    }
  }

  private rebuild(): void {
    const mixer = this.target.mixer;
    const n = this.motion[0].length;
    const clip = laughClip(
      {
        motion: { fps: FPS, streams: this.motion.map((s) => s.slice(0, n)) },
        face: { fps: 60, names: this.faceNames, values: this.face.map((v) => v.slice()) },
      },
      this.target,
      { name: 'laugh-live' },
    );
    const old = this.action;
    const action = mixer.clipAction(clip);
    action.paused = true;
    action.play();
    this.action = action;
    if (old) {
      old.stop();
      mixer.uncacheAction(old.getClip());
    }
    this.sync();
  }

  /** Sets the rolling clip to the audio clock, `latency` behind the microphone. */
  private sync(): void {
    if (!this.action) return;
    const now = this.ctx.currentTime - this.latency;
    const d = this.action.getClip().duration;
    this.action.time = Math.min(Math.max(0, now - this.offset), Math.max(0, d - 1e-3));
  }
}

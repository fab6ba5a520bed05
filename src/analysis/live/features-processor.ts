/**
 * AudioWorklet processor 'laughmotion-features': the streaming Praat pitch + intensity
 * (src/analysis/streaming.ts) on the node's input, mixed to mono by averaging its channels.
 * Final frames (t = k / 125 s from the first processed sample) are posted to the page in batches
 * after each 128-sample quantum that completed any. Output is silence (one channel), so the node can
 * be connected to the destination to keep it pulled.
 * Load it with `ctx.audioWorklet.addModule(url)` (live-features.ts does this).
 */
import { StreamingAnalyser } from '../streaming.ts';
import {
  PROCESSOR_NAME,
  type ProcessorOptions,
  packFrames,
  type ToPage,
  type ToProcessor,
} from './protocol.ts';

// The AudioWorkletGlobalScope names are not in lib.dom; read them from globalThis.
interface WorkletScope {
  AudioWorkletProcessor: new () => { readonly port: MessagePort };
  registerProcessor(name: string, ctor: unknown): void;
  sampleRate: number;
  currentFrame: number;
}
const scope = globalThis as unknown as WorkletScope;

class FeaturesProcessor extends scope.AudioWorkletProcessor {
  private readonly analyser: StreamingAnalyser | null = null;
  private mono = new Float32Array(128);
  private started = false;
  private stopped = false;
  private pushed = 0;

  constructor(options?: { processorOptions?: ProcessorOptions }) {
    super();
    try {
      this.analyser = new StreamingAnalyser(scope.sampleRate, options?.processorOptions ?? {});
    } catch (e) {
      this.send({ type: 'error', message: e instanceof Error ? e.message : String(e) });
    }
    this.port.onmessage = (ev: MessageEvent<ToProcessor>) => {
      if (ev.data.type === 'flush' && this.analyser) this.post(this.analyser.flush());
      if (ev.data.type === 'stop') this.stopped = true;
    };
  }

  private send(msg: ToPage, transfer: Transferable[] = []): void {
    this.port.postMessage(msg, transfer);
  }

  private post(frames: ReturnType<StreamingAnalyser['push']>, endFrame = scope.currentFrame): void {
    if (frames.length === 0) return;
    const data = packFrames(frames);
    this.send({ type: 'frames', data, endFrame, pushed: this.pushed }, [data.buffer]);
  }

  process(inputs: Float32Array[][]): boolean {
    const a = this.analyser;
    if (a === null || this.stopped) return false;
    if (!this.started) {
      this.started = true;
      this.send({
        type: 'ready',
        sampleRate: scope.sampleRate,
        latencySeconds: a.latencySeconds,
        startFrame: scope.currentFrame,
      });
    }
    const chans = inputs[0] ?? [];
    const n = chans.length ? chans[0].length : 128;
    if (this.mono.length !== n) this.mono = new Float32Array(n);
    const m = this.mono;
    m.fill(0);
    // No input connected (or a stopped track) counts as silence, so frame times stay on the clock.
    for (const ch of chans) for (let i = 0; i < n; i++) m[i] += ch[i];
    if (chans.length > 1) for (let i = 0; i < n; i++) m[i] /= chans.length;
    this.pushed += n;
    this.post(a.push(m), scope.currentFrame + n);
    return true;
  }
}

scope.registerProcessor(PROCESSOR_NAME, FeaturesProcessor);

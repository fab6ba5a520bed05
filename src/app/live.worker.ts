/// <reference lib="webworker" />
/**
 * Live mode off the main thread: the capture worklet's blocks come straight here (a MessagePort), go
 * through the streaming laugh (src/synthesis/streaming-laugh.ts: phones decided with a bounded
 * look-ahead, motion and face frame by frame), and the finished frames go to the page with the time
 * their sound arrived, so that the page can show how far the character is behind the microphone.
 */
import { PHONES } from '../core/phonemes.ts';
import type { CapturedBlock } from '../three/capture-worklet.ts';
import { type Bundle, parseBundle } from '../models/bundle.ts';
import { StreamingLaugh } from '../synthesis/streaming-laugh.ts';
import type { PhoneModel } from '../transcription/phone-model.ts';
import {
  LIVE_FIELDS,
  LIVE_HEAD,
  type FromLiveWorker,
  type LiveStart,
  type ToLiveWorker,
} from './live-messages.ts';
import { bundleUrls, phoneModelUrls, urlOf } from './optional-parts.ts';

declare const self: DedicatedWorkerGlobalScope;

const post = (m: FromLiveWorker, transfer: Transferable[] = []): void => self.postMessage(m, transfer);
const now = (): number => performance.timeOrigin + performance.now();

let bundlePromise: Promise<Bundle | string> | null = null;
function bundle(): Promise<Bundle | string> {
  bundlePromise ??= (async () => {
    const url = urlOf(bundleUrls, 'default.json');
    if (!url) return 'models/default.json is not in this build';
    try {
      return parseBundle(await (await fetch(url)).text(), 'models/default.json');
    } catch (e) {
      return (e as Error).message;
    }
  })();
  return bundlePromise;
}

let phonesPromise: Promise<PhoneModel> | null = null;
function phoneModel(): Promise<PhoneModel> {
  phonesPromise ??= (async () => {
    const onnx = urlOf(phoneModelUrls, 'phones.onnx');
    const side = urlOf(phoneModelUrls, 'phones.json');
    if (!onnx || !side)
      throw new Error('models/phones.onnx is not in this build: live mode needs the phone recognizer');
    const [{ loadOrt }, { loadPhoneModel }] = await Promise.all([
      import('./ort-loader.ts'),
      import('../transcription/phone-model.ts'),
    ]);
    const [bytes, sidecar] = await Promise.all([
      fetch(onnx).then((r) => r.arrayBuffer()),
      fetch(side).then((r) => r.text()),
    ]);
    return loadPhoneModel(new Uint8Array(bytes), sidecar, { ort: await loadOrt() });
  })();
  return phonesPromise;
}

/** One live stream: its engine, the arrival time of its recent blocks, the level. */
class Session {
  private readonly engine: StreamingLaugh;
  private readonly port: MessagePort;
  private readonly sampleRate: number;
  private first = -1;
  private pushed = 0;
  // Ring of recent blocks: first sample (stream index) and the time its sound reached the page.
  private readonly blockStart = new Float64Array(512);
  private readonly blockArrival = new Float64Array(512);
  private blocks = 0;
  // Level: squares of the last 150 ms.
  private readonly squares: Float64Array;
  private sq = 0;
  private sumSq = 0;
  private stopped = false;

  constructor(engine: StreamingLaugh, start: LiveStart) {
    this.engine = engine;
    this.port = start.port;
    this.sampleRate = start.sampleRate;
    this.squares = new Float64Array(Math.round(0.15 * start.sampleRate));
    this.port.onmessage = (e: MessageEvent<CapturedBlock>) => {
      // The sound reached the page when the worklet posted it: the time the block then waited behind
      // this worker's earlier blocks is part of the lag (hundreds of ms on a loaded machine). Date.now()
      // only for that wait, the worklet's only clock; the lag itself is on the performance clock.
      const waited = Math.max(0, Date.now() - e.data.posted) || 0;
      void this.block(e.data.frame, e.data.samples, now() - waited);
    };
  }

  stop(): void {
    this.stopped = true;
    this.port.onmessage = null;
    this.port.close();
  }

  private async block(frame: number, samples: Float32Array, arrival: number): Promise<void> {
    if (this.stopped) return;
    if (this.first < 0) this.first = frame;
    const slot = this.blocks++ % this.blockStart.length;
    this.blockStart[slot] = this.pushed;
    this.blockArrival[slot] = arrival;
    this.pushed += samples.length;
    for (let i = 0; i < samples.length; i++) {
      const s = samples[i] * samples[i];
      this.sumSq += s - this.squares[this.sq];
      this.squares[this.sq] = s;
      this.sq = (this.sq + 1) % this.squares.length;
    }
    const t0 = now();
    let frames: Awaited<ReturnType<StreamingLaugh['push']>>;
    try {
      frames = await this.engine.push(samples);
    } catch (e) {
      post({ type: 'error', message: (e as Error).message });
      this.stop();
      return;
    }
    if (this.stopped || frames.length === 0) return;
    const done = now();
    const data = new Float64Array(frames.length * LIVE_FIELDS);
    frames.forEach((f, i) => {
      const o = i * LIVE_FIELDS;
      const sample = Math.round(f.time * this.sampleRate);
      data[o] = f.index;
      data[o + 1] = this.arrivalOf(sample);
      data[o + 2] = (this.first + sample) / this.sampleRate;
      data[o + 3] = done;
      data[o + 4] = f.db;
      data[o + 5] = PHONES.indexOf(f.label);
      data[o + 6] = f.intensity === 'high' ? 1 : f.intensity === 'low' ? 0 : -1;
      data.set(f.angles, o + LIVE_HEAD);
      data.set(f.face, o + LIVE_HEAD + 6);
    });
    const level = 10 * Math.log10(Math.max(this.sumSq, 0) / this.squares.length + 1e-12);
    post({ type: 'frames', data, level, computeMs: done - t0 }, [data.buffer]);
  }

  /** When the block holding stream sample `s` arrived (the newest block's time if it is older than the ring). */
  private arrivalOf(s: number): number {
    const n = Math.min(this.blocks, this.blockStart.length);
    for (let i = 1; i <= n; i++) {
      const slot = (this.blocks - i) % this.blockStart.length;
      if (this.blockStart[slot] <= s) return this.blockArrival[slot];
    }
    return this.blockArrival[(this.blocks - n) % this.blockStart.length];
  }
}

let session: Session | null = null;

self.onmessage = async (ev: MessageEvent<ToLiveWorker>) => {
  const m = ev.data;
  if (m.type === 'stop') {
    session?.stop();
    session = null;
    return;
  }
  session?.stop();
  session = null;
  try {
    const [b, phones] = await Promise.all([bundle(), phoneModel()]);
    const motion = typeof b !== 'string' && b.generators !== undefined;
    const engine = new StreamingLaugh(motion ? (b as Bundle) : null, phones, m.sampleRate, {
      model: m.model,
      seed: m.seed,
      expressiveness: m.expressiveness,
    });
    session = new Session(engine, m);
    post({
      type: 'ready',
      latencySeconds: engine.latencySeconds,
      motion,
      note: motion ? undefined : `motion synthesis is not in this build (${b as string})`,
    });
  } catch (e) {
    post({ type: 'error', message: (e as Error).message });
  }
};

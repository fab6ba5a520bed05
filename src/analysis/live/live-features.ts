/**
 * Page side of the live features (DOM): pitch and energy of a microphone or any MediaStream or
 * AudioNode, at 125 fps, from the AudioWorklet in features-processor.ts.
 *
 *   const ctx = new AudioContext();
 *   const live = await startLiveFeatures(ctx, await openMicrophone(), (frames) => { ... });
 *   // frames: { index, time, f0 (Hz, 0 = unvoiced), strength, db, contextTime, finalTime }[]
 *   live.latencySeconds  // how long after its sound a frame's values are final (0.044 s by default)
 *   live.stop();
 *
 * Frame k describes the sound at `time` = k / 125 s after the first analysed sample, i.e. at
 * AudioContext time `contextTime`; its values are final at `finalTime` (<= contextTime +
 * latencySeconds + one 128-sample quantum) and reach the callback after the message hop (measured in
 * headless Chromium: a median 49 ms after the sound at the default lag). Values are Praat's (src/analysis/praat-*.ts) with a fixed-lag path finder
 * (src/analysis/streaming.ts: `lag` frames of look-ahead, default 3) and a running global peak.
 * Autoplay: the context must be resumed after a user gesture (or capture must be active).
 */
import { type StreamFrame, StreamingAnalyser } from '../streaming.ts';
import processorUrl from './features-processor.ts?worker&url';
import { PROCESSOR_NAME, type ProcessorOptions, type ToPage, unpackFrames } from './protocol.ts';

export interface LiveFrame extends StreamFrame {
  /** AudioContext time of the frame's sound (s). */
  contextTime: number;
  /** AudioContext time at which the worklet had its final values (end of that quantum). */
  finalTime: number;
}

export interface LiveFeatures {
  node: AudioWorkletNode;
  sampleRate: number;
  latencySeconds: number;
  /** Resolves when the processor has started (first quantum); rejects if it could not start. */
  ready: Promise<void>;
  /** Asks the processor for the frames still waiting for look-ahead (e.g. at the end of a file). */
  flush(): void;
  stop(): void;
}

const loaded = new WeakMap<BaseAudioContext, Promise<void>>();

function loadModule(ctx: BaseAudioContext): Promise<void> {
  let p = loaded.get(ctx);
  if (p === undefined) {
    p = ctx.audioWorklet.addModule(processorUrl);
    loaded.set(ctx, p);
  }
  return p;
}

/** A raw microphone stream (no echo cancellation, noise suppression or gain control). */
export function openMicrophone(): Promise<MediaStream> {
  return navigator.mediaDevices.getUserMedia({
    audio: { echoCancellation: false, noiseSuppression: false, autoGainControl: false },
  });
}

export async function startLiveFeatures(
  ctx: BaseAudioContext,
  source: MediaStream | AudioNode,
  onFrames: (frames: LiveFrame[]) => void,
  options: ProcessorOptions = {},
): Promise<LiveFeatures> {
  await loadModule(ctx);
  const node = new AudioWorkletNode(ctx, PROCESSOR_NAME, {
    numberOfInputs: 1,
    numberOfOutputs: 1,
    outputChannelCount: [1],
    processorOptions: options,
  });
  let input: AudioNode;
  if (source instanceof MediaStream) {
    if (!(ctx instanceof AudioContext)) throw new Error('a MediaStream needs a realtime AudioContext');
    input = ctx.createMediaStreamSource(source);
  } else input = source;
  input.connect(node);
  node.connect(ctx.destination);

  let fail: (e: Error) => void = () => {};
  const ready = new Promise<void>((resolve, reject) => {
    fail = reject;
    node.port.onmessage = (ev: MessageEvent<ToPage>) => {
      const m = ev.data;
      if (m.type === 'ready') resolve();
      else if (m.type === 'frames') {
        const sr = ctx.sampleRate;
        const finalTime = m.endFrame / sr;
        const offset = (m.endFrame - m.pushed) / sr;
        onFrames(unpackFrames(m.data).map((f) => ({ ...f, contextTime: offset + f.time, finalTime })));
      } else fail(new Error(`features worklet: ${m.message}`));
    };
  });
  ready.catch(() => {});
  return {
    node,
    sampleRate: ctx.sampleRate,
    // The same analyser the processor builds, for its figure (cheap: tables only).
    latencySeconds: new StreamingAnalyser(ctx.sampleRate, options).latencySeconds,
    ready,
    flush: () => node.port.postMessage({ type: 'flush' }),
    stop: () => {
      node.port.postMessage({ type: 'stop' });
      input.disconnect(node);
      node.disconnect();
      node.port.onmessage = null;
    },
  };
}

/**
 * The microphone's way in: an AudioWorklet that posts every render quantum (128 samples, mono mix of
 * its input) with its AudioContext sample frame, to its own port or to a port it is handed
 * (`{ port }`: a worker's, so the samples skip the page's busy main thread). Inline source, so no
 * bundler needs to know about worklets. An input without channels posts silence: frame times stay
 * on the context's clock.
 */
const SOURCE = `class LaughmotionCapture extends AudioWorkletProcessor {
  constructor() { super(); this.out = this.port; this.port.onmessage = (e) => { if (e.data && e.data.port) this.out = e.data.port; }; }
  process(inputs) {
    const c = inputs[0];
    const n = c && c.length ? c[0].length : 128;
    const m = new Float32Array(n);
    if (c && c.length) {
      for (const x of c) for (let k = 0; k < n; k++) m[k] += x[k];
      if (c.length > 1) for (let k = 0; k < n; k++) m[k] /= c.length;
    }
    this.out.postMessage({ frame: currentFrame, samples: m, posted: Date.now() }, [m.buffer]);
    return true;
  }
}
registerProcessor('laughmotion-capture', LaughmotionCapture);`;

/** What the capture worklet posts: the context frame of the first sample and the quantum's samples. */
export interface CapturedBlock {
  frame: number;
  samples: Float32Array;
  /**
   * Date.now() when the worklet posted it (a worklet has no performance.now()): a receiver busy with
   * earlier blocks can tell how long this one waited for it.
   */
  posted: number;
}

const added = new WeakMap<BaseAudioContext, Promise<void>>();

/** Adds the capture processor to ctx (once per context). */
export function addCaptureWorklet(ctx: BaseAudioContext): Promise<void> {
  let p = added.get(ctx);
  if (!p) {
    const url = URL.createObjectURL(new Blob([SOURCE], { type: 'text/javascript' }));
    p = ctx.audioWorklet.addModule(url).finally(() => URL.revokeObjectURL(url));
    added.set(ctx, p);
  }
  return p;
}

export interface Capture {
  node: AudioWorkletNode;
  source: MediaStreamAudioSourceNode;
  stop(): void;
}

/**
 * Connects `stream` to a capture node (pulled through a muted gain, so nothing reaches the
 * speakers). Its blocks go to `port` when given, else to node.port.
 */
export async function startCapture(
  ctx: AudioContext,
  stream: MediaStream,
  port?: MessagePort,
): Promise<Capture> {
  await addCaptureWorklet(ctx);
  const source = ctx.createMediaStreamSource(stream);
  const node = new AudioWorkletNode(ctx, 'laughmotion-capture', {
    numberOfOutputs: 1,
    outputChannelCount: [1],
  });
  if (port) node.port.postMessage({ port }, [port]);
  source.connect(node);
  const mute = ctx.createGain();
  mute.gain.value = 0;
  node.connect(mute).connect(ctx.destination);
  return {
    node,
    source,
    stop() {
      source.disconnect();
      node.disconnect();
      mute.disconnect();
      node.port.onmessage = null;
    },
  };
}

/**
 * Messages between the features AudioWorklet (features-processor.ts) and the page (live-features.ts).
 * Frames travel packed, FIELDS numbers per frame, in a transferred Float64Array.
 */
import type { StreamFrame, StreamingOptions } from '../streaming.ts';

export const PROCESSOR_NAME = 'laughmotion-features';

/** index, time (s from the first processed sample), f0 (Hz, 0 = unvoiced), strength, dB. */
export const FIELDS = 5;

export type ToPage =
  | { type: 'ready'; sampleRate: number; latencySeconds: number; startFrame: number }
  /**
   * endFrame: the sample frame (AudioContext clock) just after the quantum that completed them;
   * pushed: samples analysed so far. endFrame - pushed maps analyser time to the context clock (it
   * grows if the audio thread ever skipped the processor).
   */
  | { type: 'frames'; data: Float64Array; endFrame: number; pushed: number }
  | { type: 'error'; message: string };

export type ToProcessor = { type: 'flush' } | { type: 'stop' };

export type ProcessorOptions = StreamingOptions;

export function packFrames(frames: readonly StreamFrame[]): Float64Array {
  const out = new Float64Array(frames.length * FIELDS);
  frames.forEach((f, i) => {
    out.set([f.index, f.time, f.f0, f.strength, f.db], i * FIELDS);
  });
  return out;
}

export function unpackFrames(data: Float64Array): StreamFrame[] {
  const out: StreamFrame[] = [];
  for (let i = 0; i + FIELDS <= data.length; i += FIELDS)
    out.push({ index: data[i], time: data[i + 1], f0: data[i + 2], strength: data[i + 3], db: data[i + 4] });
  return out;
}

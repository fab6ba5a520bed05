/** Messages between the page's live mode (live.ts) and its worker (live.worker.ts). */
import type { ModelChoice } from './pipeline-messages.ts';

export interface LiveStart {
  type: 'start';
  /** The capture worklet's blocks arrive here (src/three/capture-worklet.ts). */
  port: MessagePort;
  sampleRate: number;
  model: ModelChoice;
  seed: number;
  expressiveness: number;
}

export type ToLiveWorker = LiveStart | { type: 'stop' };

export type FromLiveWorker =
  | {
      type: 'ready';
      /** Seconds from a frame's sound until it is decided and synthesized (before computing time). */
      latencySeconds: number;
      /** Whether body motion is synthesized (else the face only, with the reason). */
      motion: boolean;
      note?: string;
    }
  /** FIELDS numbers per frame (see LIVE_FIELDS), and the microphone level (dBFS, last 150 ms). */
  | { type: 'frames'; data: Float64Array; level: number; computeMs: number }
  | { type: 'error'; message: string };

/**
 * Per frame: index, arrival (ms, performance.timeOrigin + now(): when the capture worklet posted the
 * block holding the frame's sound, whatever it then waited for the worker), context time of the sound (s), done (ms, same clock: when it was
 * synthesized), energy dB, phone index (PHONES), intensity (1 high, 0 low, -1 none), 6 angles, the face
 * weights (FACE_SHAPES order).
 */
export const LIVE_HEAD = 7;
export const LIVE_FIELDS = LIVE_HEAD + 6 + 11;

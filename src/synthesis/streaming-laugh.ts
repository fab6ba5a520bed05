/**
 * A laugh from a live sound, frame by frame: samples in, body angles and face weights out for each
 * 125 fps frame, a bounded time after the frame's sound. It chains the streaming phone decision
 * (src/transcription/streaming-phones.ts: bounded look-ahead, fixed-lag Viterbi), the incremental
 * motion synthesis (incremental.ts) and the incremental face (incremental-face.ts). DOM-free: the demo
 * runs it in a worker (src/app/live.worker.ts), laughmotion/three's MicrophoneLaugh on the page.
 *
 * Frame k describes the sound at k / 125 s after the first pushed sample. Its values are final
 * `latencySeconds` after that sound (phone decision plus the motion smoothing's look-ahead), plus the
 * time the computation takes.
 */
import { N_STREAMS } from '../core/streams.ts';
import { generatorKey, type Intensity, type Phone } from '../core/phonemes.ts';
import type { Bundle } from '../models/bundle.ts';
import type { PhoneModel } from '../transcription/phone-model.ts';
import { StreamingPhones, type StreamingPhoneOptions } from '../transcription/streaming-phones.ts';
import { FEATURE_FPS } from '../transcription/frame-features.ts';
import { IncrementalFace } from './incremental-face.ts';
import { IncrementalSynthesizer } from './incremental.ts';

export interface StreamingLaughOptions extends StreamingPhoneOptions {
  /** A model kind id (models/kinds); default 'ctplhmm'. */
  model?: string;
  seed?: number;
  expressiveness?: number;
  /** The motion smoothing's half-width (incremental.ts); default 1: 2 frames (16 ms) of look-ahead. */
  smoothHalf?: number;
}

export interface LiveLaughFrame {
  index: number;
  /** Seconds after the first pushed sample. */
  time: number;
  label: Phone;
  intensity: Intensity | null;
  /** Energy (dB) of the frame's sound. */
  db: number;
  /** The 6 angles (degrees, streams.ts order); the rest pose (zeros) without a bundle. */
  angles: Float64Array;
  /** Face weights in FACE_SHAPES order. */
  face: Float32Array;
}

export class StreamingLaugh {
  readonly phones: StreamingPhones;
  private readonly synth: IncrementalSynthesizer | null;
  private readonly face: IncrementalFace;
  /** Decided frames waiting for the motion's look-ahead. */
  private readonly pending: { label: Phone; intensity: Intensity | null; db: number; face: Float32Array }[] =
    [];
  private readonly lookahead: number;

  constructor(
    bundle: Bundle | null,
    phoneModel: PhoneModel,
    sampleRate: number,
    options: StreamingLaughOptions = {},
  ) {
    this.phones = new StreamingPhones(phoneModel, sampleRate, options);
    const seed = options.seed ?? 1;
    this.synth = bundle
      ? new IncrementalSynthesizer(bundle, {
          model: options.model ?? 'ctplhmm',
          seed,
          expressiveness: options.expressiveness,
          smoothHalf: options.smoothHalf ?? 1,
        })
      : null;
    this.lookahead = this.synth?.lookahead ?? 0;
    this.face = new IncrementalFace({ seed, fps: FEATURE_FPS });
  }

  /** Seconds from a frame's sound until it comes out (before computing time). */
  get latencySeconds(): number {
    return this.phones.latencySeconds + this.lookahead / FEATURE_FPS;
  }

  /** Feeds samples; resolves to the frames completed by them (calls are processed in order). */
  async push(samples: Float32Array): Promise<LiveLaughFrame[]> {
    return this.frames(await this.phones.push(samples));
  }

  /** End of the stream: every remaining frame. */
  async flush(): Promise<LiveLaughFrame[]> {
    const out = this.frames(await this.phones.flush());
    if (this.synth) for (const f of this.synth.flush()) out.push(this.complete(f.index, f.angles));
    return out;
  }

  private frames(decided: Awaited<ReturnType<StreamingPhones['push']>>): LiveLaughFrame[] {
    const out: LiveLaughFrame[] = [];
    for (const p of decided) {
      const face = this.face.push(p.label, p.intensity, p.db).slice();
      this.pending.push({ label: p.label, intensity: p.intensity, db: p.db, face });
      if (!this.synth) {
        out.push(this.complete(p.index, new Float64Array(N_STREAMS)));
        continue;
      }
      const f = this.synth.push(generatorKey(p.label, p.intensity), p.f0, p.db);
      if (f) out.push(this.complete(f.index, f.angles));
    }
    return out;
  }

  private complete(index: number, angles: Float64Array): LiveLaughFrame {
    const p = this.pending.shift()!;
    return {
      index,
      time: index / FEATURE_FPS,
      label: p.label,
      intensity: p.intensity,
      db: p.db,
      angles,
      face: p.face,
    };
  }
}

/**
 * Pseudo-phones on line (live microphone): samples in, one decided phone per 125 fps frame out, a
 * bounded time after the frame's sound. The offline pipeline of transcribe.ts, made causal:
 * streaming-features.ts (the classifier's input with `lookahead` frames of future context) -> the
 * same ONNX classifier and silence gate -> streaming-decoder.ts (fixed-lag Viterbi, `lag` frames)
 * -> low/high intensity by the model's intensity regression on the phone so far (its duration taken
 * as at least the phone's typical one, since the phone has only begun when it must be synthesized).
 *
 * A frame's phone is final (lookahead + lag) frames plus the analysis windows after its sound:
 * `latencySeconds` (by default 3 + 2 frames and 32 ms: 72 ms).
 */
import type { Intensity, Phone } from '../core/phonemes.ts';
import type { BaseFeatures } from './frame-features.ts';
import { FEATURE_FPS, INPUT_DIM } from './frame-features.ts';
import {
  type IntensityContext,
  intensityContext,
  predictIntensity,
  segmentIntensityFeatures,
} from './intensity.ts';
import type { PhoneModel } from './phone-model.ts';
import { StreamingPhoneDecoder } from './streaming-decoder.ts';
import {
  type StreamingFeatureOptions,
  StreamingFrameFeatures,
  type StreamingRow,
} from './streaming-features.ts';
import { gateSilence } from './transcribe.ts';

export interface StreamingPhoneOptions extends StreamingFeatureOptions {
  /** Frames the decoder waits before deciding a frame; default 2 (16 ms). */
  lag?: number;
}

export interface StreamingPhoneFrame {
  index: number;
  label: Phone;
  intensity: Intensity | null;
  /** The frame's pitch (Hz, 0 unvoiced) and energy (dB), as the synthesis and the face need them. */
  f0: number;
  db: number;
  /** Posterior of the decided label at this frame. */
  confidence: number;
}

const HISTORY = 10 * FEATURE_FPS;

export class StreamingPhones {
  readonly model: PhoneModel;
  readonly features: StreamingFrameFeatures;
  readonly decoder: StreamingPhoneDecoder;
  private readonly K: number;
  private readonly sil: number;
  private queue: Promise<unknown> = Promise.resolve();
  // Per-frame values of the rows made so far, by frame index (history ring).
  private readonly f0 = new Float64Array(HISTORY);
  private readonly db = new Float64Array(HISTORY);
  private readonly post: Float32Array;
  private rows = 0;
  private decided = 0;
  private segLabel = -1;
  private segStart = 0;
  private ctxFrom = 0;

  constructor(model: PhoneModel, sampleRate: number, options: StreamingPhoneOptions = {}) {
    this.model = model;
    const s = model.sidecar;
    this.features = new StreamingFrameFeatures(sampleRate, { featureOptions: s.featureOptions, ...options });
    this.decoder = new StreamingPhoneDecoder(s.segmentModel, { ...s.decode, lag: options.lag });
    this.K = s.labels.length;
    this.sil = s.labels.indexOf('sil');
    this.post = new Float32Array(HISTORY * this.K);
  }

  /** Seconds from a frame's sound until its phone is decided (before any computing time). */
  get latencySeconds(): number {
    return this.features.latencySeconds + this.decoder.lag / FEATURE_FPS;
  }

  /** Feeds samples; resolves to the frames decided by them (calls are processed in order). */
  push(samples: Float32Array): Promise<StreamingPhoneFrame[]> {
    const copy = samples.slice();
    const p = this.queue.then(() => this.process(this.features.push(copy), false));
    this.queue = p.catch(() => {});
    return p;
  }

  /** End of the stream: every remaining frame. */
  flush(): Promise<StreamingPhoneFrame[]> {
    const p = this.queue.then(() => this.process(this.features.flush(), true));
    this.queue = p.catch(() => {});
    return p;
  }

  private async process(rows: StreamingRow[], atEnd: boolean): Promise<StreamingPhoneFrame[]> {
    const out: StreamingPhoneFrame[] = [];
    const K = this.K;
    if (rows.length > 0) {
      const s = this.model.sidecar;
      const n = rows.length;
      const x = new Float32Array(n * INPUT_DIM);
      rows.forEach((r, i) => {
        const o = i * INPUT_DIM;
        for (let j = 0; j < INPUT_DIM; j++) x[o + j] = (r.x[j] - s.featureMean[j]) / s.featureSd[j];
      });
      // Row by row, as they come live: the classifier's arithmetic (and so the decisions) then does
      // not depend on how the samples were split into blocks.
      const post = new Float32Array(n * K);
      for (let i = 0; i < n; i++)
        post.set(
          await this.model.classifier.predict(x.subarray(i * INPUT_DIM, (i + 1) * INPUT_DIM), 1),
          i * K,
        );
      // The offline silence gate, on these frames with the running reference.
      const gate: BaseFeatures = {
        nFrames: n,
        data: new Float32Array(0),
        acoustic: {
          fps: FEATURE_FPS,
          pitchHz: new Float64Array(n),
          energyDb: Float64Array.from(rows, (r) => r.db),
        },
        referenceDb: rows[n - 1].referenceDb,
        rawReferenceDb: this.features.rawReferenceDb,
      };
      gateSilence(post, gate, this.sil, K);
      for (let i = 0; i < n; i++) {
        const r = rows[i];
        const h = r.index % HISTORY;
        this.f0[h] = r.f0;
        this.db[h] = r.db;
        this.post.set(post.subarray(i * K, (i + 1) * K), h * K);
        this.rows = r.index + 1;
        for (const label of this.decoder.push(post.subarray(i * K, (i + 1) * K))) out.push(this.frame(label));
      }
    }
    if (atEnd) for (const label of this.decoder.flush()) out.push(this.frame(label));
    return out;
  }

  private frame(label: number): StreamingPhoneFrame {
    const k = this.decided++;
    const h = k % HISTORY;
    const labels = this.model.sidecar.labels;
    if (label !== this.segLabel) {
      this.segLabel = label;
      this.segStart = k;
    }
    let intensity: Intensity | null = null;
    if (labels[label] !== 'sil') {
      const ctx = this.context();
      const d = this.model.sidecar.segmentModel.durations[label];
      const typical = Math.round(Math.exp(d.logMean));
      // Frames of the phone known so far (decided ones and the rows after them), in the context's window.
      const a = Math.max(this.segStart, this.ctxFrom) - this.ctxFrom;
      const b = this.rows - this.ctxFrom;
      const f = segmentIntensityFeatures(ctx, a, Math.max(b, a + typical));
      // segmentIntensityFeatures clamps the energy to the known frames; the duration is at least typical.
      intensity = predictIntensity(this.model.sidecar.intensity, f, label);
    }
    return {
      index: k,
      label: labels[label],
      intensity,
      f0: this.f0[h],
      db: this.db[h],
      confidence: this.post[h * this.K + label],
    };
  }

  /** The intensity model's recording-level context over the last frames (the running reference). */
  private context(): IntensityContext {
    const from = Math.max(0, this.rows - HISTORY);
    const n = this.rows - from;
    const pitchHz = new Float64Array(n);
    const energyDb = new Float64Array(n);
    for (let i = 0; i < n; i++) {
      pitchHz[i] = this.f0[(from + i) % HISTORY];
      energyDb[i] = this.db[(from + i) % HISTORY];
    }
    this.ctxFrom = from;
    return intensityContext({ fps: FEATURE_FPS, pitchHz, energyDb }, this.features.referenceDb);
  }
}

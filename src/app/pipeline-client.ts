import type { AudioData, AudioFeatures, PhoneSegment } from '../core/types.ts';
import type { FaceTrack } from '../face/face-shapes.ts';
import type {
  AnalysisResult,
  ModelChoice,
  PipelineStatus,
  TakeResult,
  WorkerRequest,
  WorkerResponse,
} from './pipeline-messages.ts';

type Progress = (stage: string, fraction: number) => void;
type Body<T> = T extends unknown ? Omit<T, 'id'> : never;

/** Promise-based front of the pipeline worker. */
export class PipelineClient {
  private worker: Worker;
  private next = 1;
  private pending = new Map<
    number,
    { resolve: (v: unknown) => void; reject: (e: Error) => void; progress?: Progress }
  >();

  constructor() {
    this.worker = new Worker(new URL('./pipeline.worker.ts', import.meta.url), { type: 'module' });
    this.worker.onmessage = (ev: MessageEvent<WorkerResponse>) => {
      const m = ev.data;
      const p = this.pending.get(m.id);
      if (!p) return;
      if (m.type === 'progress') p.progress?.(m.stage, m.fraction);
      else {
        this.pending.delete(m.id);
        if (m.type === 'result') p.resolve(m.result);
        else p.reject(new Error(m.message));
      }
    };
  }

  private call<T>(req: Body<WorkerRequest>, progress?: Progress, transfer: Transferable[] = []): Promise<T> {
    const id = this.next++;
    return new Promise<T>((resolve, reject) => {
      this.pending.set(id, { resolve: resolve as (v: unknown) => void, reject, progress });
      this.worker.postMessage({ ...req, id } as WorkerRequest, transfer);
    });
  }

  /** Loads a model bundle (JSON text); resolves to the new status, rejects with the validation error. */
  loadBundle(text: string, name: string): Promise<PipelineStatus> {
    return this.call({ type: 'bundle', text, name });
  }

  status(): Promise<PipelineStatus> {
    return this.call({ type: 'status' });
  }

  analyze(
    audio: AudioData,
    name: string,
    phones?: PhoneSegment[],
    progress?: Progress,
  ): Promise<AnalysisResult> {
    return this.call({ type: 'analyze', audio, name, phones }, progress);
  }

  synthesize(
    phones: PhoneSegment[],
    features: AudioFeatures | null,
    model: ModelChoice,
    seed: number,
    duration: number,
    progress?: Progress,
    expressiveness = 1,
  ): Promise<TakeResult> {
    return this.call(
      { type: 'synthesize', phones, features, model, seed, duration, expressiveness },
      progress,
    );
  }

  face(
    phones: PhoneSegment[],
    features: AudioFeatures | null,
    seed: number,
    duration: number,
  ): Promise<FaceTrack> {
    return this.call({ type: 'face', phones, features, seed, duration });
  }
}

/**
 * Node-only: a persistent pool of pitch workers (pitch-worker.ts) for the parallel offline analysis,
 * started by the project's one worker boot (src/core/node/worker-boot.ts). Idle workers are unref'd, so a pool left open does not keep the
 * process alive; they are ref'd while a job runs. `close()` terminates them.
 */
import { Worker } from 'node:worker_threads';
import { workerBootUrl } from '../../core/node/worker-boot.ts';
import type { PitchJob, PitchWorkerReply } from './pitch-job.ts';

interface Running {
  job: PitchJob;
  resolve: () => void;
  reject: (e: Error) => void;
}

export class PitchWorkerPool {
  private readonly workers: Worker[] = [];
  private readonly running = new Map<number, Running>();
  private readonly booted: Promise<void>[] = [];
  private nextId = 1;
  private closed = false;
  private failure: Error | null = null;

  constructor(size: number) {
    if (!(Number.isInteger(size) && size >= 1))
      throw new RangeError(`pool size must be an integer >= 1, got ${size}`);
    // The worker says 'up' once its module (and so its message handler) is loaded.
    const boot = workerBootUrl(
      new URL('./pitch-worker.ts', import.meta.url),
      `(await import('node:worker_threads')).parentPort.postMessage('up');`,
    );
    for (let i = 0; i < size; i++) {
      const w = new Worker(boot);
      w.unref();
      let up: () => void = () => {};
      const booted = new Promise<void>((resolve, reject) => {
        up = resolve;
        w.once('error', reject);
        w.once('exit', () => reject(new Error('pitch worker exited during start-up')));
      });
      booted.catch(() => {}); // reported by ready() and by fail()
      this.booted.push(booted);
      // Job replies can come before 'up' (a queued job runs as soon as the handler exists).
      w.on('message', (m: PitchWorkerReply | 'up') => {
        if (m === 'up') up();
        else if (m.kind === 'error') this.fail(new Error(`pitch worker: ${m.message}`));
        else this.check(m.id);
      });
      w.on('error', (e) => this.fail(e as Error));
      w.on('exit', (code) => {
        if (!this.closed) this.fail(new Error(`pitch worker exited with code ${code}`));
      });
      this.workers.push(w);
    }
  }

  /** False once closed or after a worker failed (then make a new pool). */
  get usable(): boolean {
    return !this.closed && this.failure === null;
  }

  get size(): number {
    return this.workers.length;
  }

  /** Resolves when every worker has loaded its module (start-up is measured with this). */
  async ready(): Promise<void> {
    await Promise.all(this.booted);
  }

  /**
   * Runs `job` on every worker while `meanwhile` and then `mainShare` (which should claim chunks
   * too) run on this thread; resolves when every chunk is finished.
   */
  async run(
    job: Omit<PitchJob, 'id'>,
    meanwhile: () => void,
    mainShare: (job: PitchJob) => void,
  ): Promise<void> {
    if (this.closed) throw new Error('pitch worker pool is closed');
    if (this.failure) throw this.failure;
    const full: PitchJob = { ...job, id: this.nextId++ };
    const done = new Promise<void>((resolve, reject) => {
      this.running.set(full.id, { job: full, resolve, reject });
    });
    if (this.running.size === 1) for (const w of this.workers) w.ref();
    for (const w of this.workers) w.postMessage(full);
    try {
      meanwhile();
      mainShare(full);
    } catch (e) {
      // A chunk this thread claimed will never finish: give the job up (the workers run out of
      // chunks by themselves).
      this.finish(full.id);
      throw e;
    }
    this.check(full.id);
    await done;
  }

  private check(id: number): void {
    const r = this.running.get(id);
    if (!r || Atomics.load(r.job.control, 1) < r.job.nChunks) return;
    this.finish(id);
    r.resolve();
  }

  private finish(id: number): void {
    this.running.delete(id);
    if (this.running.size === 0) for (const w of this.workers) w.unref();
  }

  private fail(e: Error): void {
    this.failure ??= e;
    for (const [id, r] of [...this.running]) {
      this.finish(id);
      r.reject(e);
    }
  }

  async close(): Promise<void> {
    if (this.closed) return;
    this.closed = true;
    this.fail(new Error('pitch worker pool closed'));
    await Promise.all(this.workers.map((w) => w.terminate()));
  }
}

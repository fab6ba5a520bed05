/**
 * Node-only: a tiny worker_threads pool running TypeScript workers under tsx (a worker cannot load .ts by
 * itself, so each one boots through tsx's ESM register API first). Tasks go to the first idle worker.
 */
import { Worker } from 'node:worker_threads';

interface Pending {
  resolve: (v: unknown) => void;
  reject: (e: Error) => void;
  onEvent?: (e: unknown) => void;
}

export class WorkerPool {
  private readonly workers: Worker[] = [];
  private readonly idle: Worker[] = [];
  private readonly queue: { msg: unknown; pending: Pending }[] = [];
  /** Tasks for one worker (runOn), served before the shared queue. */
  private readonly own = new Map<Worker, { msg: unknown; pending: Pending }[]>();
  private readonly busy = new Map<Worker, Pending>();

  constructor(moduleUrl: URL, size: number) {
    const api = import.meta.resolve('tsx/esm/api');
    const code = `const { register } = await import(${JSON.stringify(api)}); register(); await import(${JSON.stringify(moduleUrl.href)});`;
    const boot = new URL(`data:text/javascript,${encodeURIComponent(code)}`);
    for (let i = 0; i < size; i++) {
      const w = new Worker(boot);
      w.on('message', (m: { kind: 'event' | 'done' | 'error'; value: unknown }) => {
        const p = this.busy.get(w);
        if (!p) return;
        if (m.kind === 'event') {
          p.onEvent?.(m.value);
          return;
        }
        this.busy.delete(w);
        if (m.kind === 'done') p.resolve(m.value);
        else p.reject(new Error(String(m.value)));
        this.release(w);
      });
      w.on('error', (e) => {
        const p = this.busy.get(w);
        this.busy.delete(w);
        p?.reject(e as Error);
      });
      this.workers.push(w);
      this.idle.push(w);
    }
  }

  private release(w: Worker): void {
    const next = this.own.get(w)?.shift() ?? this.queue.shift();
    if (next) {
      this.busy.set(w, next.pending);
      w.postMessage(next.msg);
    } else this.idle.push(w);
  }

  run<T>(msg: unknown, onEvent?: (e: unknown) => void): Promise<T> {
    return new Promise<T>((resolve, reject) => {
      const pending: Pending = { resolve: resolve as (v: unknown) => void, reject, onEvent };
      const w = this.idle.pop();
      if (w) {
        this.busy.set(w, pending);
        w.postMessage(msg);
      } else this.queue.push({ msg, pending });
    });
  }

  get size(): number {
    return this.workers.length;
  }

  /** Runs `msg` on worker `index` (for state a worker keeps between tasks), after that worker's current task. */
  runOn<T>(index: number, msg: unknown): Promise<T> {
    const w = this.workers[index];
    return new Promise<T>((resolve, reject) => {
      const pending: Pending = { resolve: resolve as (v: unknown) => void, reject };
      const at = this.idle.indexOf(w);
      if (at >= 0) {
        this.idle.splice(at, 1);
        this.busy.set(w, pending);
        w.postMessage(msg);
      } else {
        const q = this.own.get(w) ?? [];
        q.push({ msg, pending });
        this.own.set(w, q);
      }
    });
  }

  /** Runs `msg` on an idle worker, or returns null at once when every worker is busy. */
  tryRun<T>(msg: unknown): Promise<T> | null {
    return this.idle.length > 0 ? this.run<T>(msg) : null;
  }

  async close(): Promise<void> {
    await Promise.all(this.workers.map((w) => w.terminate()));
  }
}

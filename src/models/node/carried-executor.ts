/**
 * Node-only: carried training's units on worker threads (train-carried.ts CarriedExecutor). Band fits
 * queue on the pool; the coupling's E-step stays in this thread, and each of its per-chain M-steps goes
 * to a worker that is idle at that moment or else runs here, so no thread waits while another has work.
 */
import { type CouplingMStepResult, mStepU } from '../coupled/switching-coupling.ts';
import type { CarriedBandFit, CarriedExecutor } from '../train-carried.ts';
import type { WorkerTask } from './train-worker.ts';
import type { WorkerPool } from './worker-pool.ts';

const tick = () => new Promise<void>((resolve) => setImmediate(resolve));

export function poolExecutor(pool: WorkerPool): CarriedExecutor {
  return {
    band: (unit) => pool.run<CarriedBandFit>({ task: 'carried-band', unit } satisfies WorkerTask),
    async couplingMSteps(inputs) {
      const out = new Array<CouplingMStepResult>(inputs.length);
      const away: Promise<void>[] = [];
      for (const [c, input] of inputs.entries()) {
        await tick();
        const sent = pool.tryRun<CouplingMStepResult>({ task: 'coupling-mstep', input } satisfies WorkerTask);
        if (sent)
          away.push(
            sent.then((r) => {
              out[c] = r;
            }),
          );
        else out[c] = mStepU(input);
      }
      await Promise.all(away);
      return out;
    },
    pause: tick,
  };
}

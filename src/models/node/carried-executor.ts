/**
 * Node-only: carried training's units on worker threads (train-carried.ts CarriedExecutor). Band fits
 * queue on the pool. The coupling's E-step is split by sequences into consecutive shards of about equal
 * frames, one in this thread and one per worker (each worker keeps its shard's paths between iterations);
 * each per-chain M-step goes to a worker that is idle at that moment or else runs here.
 */
import {
  type CouplingExamples,
  type CouplingMStepResult,
  CouplingShard,
  concatExamples,
  mStepU,
} from '../coupled/switching-coupling.ts';
import type { CarriedBandFit, CarriedExecutor } from '../train-carried.ts';
import type { WorkerTask } from './train-worker.ts';
import type { WorkerPool } from './worker-pool.ts';

const tick = () => new Promise<void>((resolve) => setImmediate(resolve));

/** Boundaries of `parts` consecutive ranges with about equal total length. */
export function splitByLength(lengths: readonly number[], parts: number): number[] {
  const total = lengths.reduce((a, b) => a + b, 0);
  const cuts = [0];
  let acc = 0;
  for (let r = 0; r < lengths.length && cuts.length < parts; r++) {
    acc += lengths[r];
    if (acc >= (total * cuts.length) / parts) cuts.push(r + 1);
  }
  while (cuts.length < parts) cuts.push(lengths.length);
  cuts.push(lengths.length);
  return cuts;
}

let nextShard = 1;

/**
 * `estepWorkers` workers (default: 1 on a pool of 2, so that this thread and one worker share the
 * E-step on 2 cores) take a shard each besides this thread.
 */
export function poolExecutor(pool: WorkerPool, estepWorkers = Math.min(1, pool.size)): CarriedExecutor {
  return {
    band: (unit) => pool.run<CarriedBandFit>({ task: 'carried-band', unit } satisfies WorkerTask),
    async couplingEStep(chainsByGroup, seqs, seed) {
      const cuts = splitByLength(
        seqs.map((s) => s.group.length),
        estepWorkers + 1,
      );
      const local = new CouplingShard(chainsByGroup, seqs.slice(0, cuts[1]), 0, seed);
      const ids = Array.from({ length: estepWorkers }, () => nextShard++);
      await Promise.all(
        ids.map((id, w) =>
          pool.runOn(w, {
            task: 'shard-open',
            id,
            chainsByGroup,
            seqs: seqs.slice(cuts[w + 1], cuts[w + 2]),
            first: cuts[w + 1],
            seed,
          } satisfies WorkerTask),
        ),
      );
      return {
        async run(it, U, sweeps) {
          const away = ids.map((id, w) =>
            pool.runOn<CouplingExamples[]>(w, {
              task: 'shard-estep',
              id,
              it,
              U,
              sweeps,
            } satisfies WorkerTask),
          );
          const here = local.estep(it, U, sweeps);
          const parts = [here, ...(await Promise.all(away))];
          return here.map((_, c) => concatExamples(parts.map((p) => p[c])));
        },
        async close() {
          local.close();
          await Promise.all(
            ids.map((id, w) => pool.runOn(w, { task: 'shard-close', id } satisfies WorkerTask)),
          );
        },
      };
    },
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
  };
}

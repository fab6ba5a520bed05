/** Runs one slice of a campaign in a worker thread; the parent watches `progress` to catch hangs. */
import { parentPort, workerData } from 'node:worker_threads';
import { runCampaign } from './campaign.ts';
import { makeTargets } from './targets.ts';

const { target, from, to, seed, skip, progress } = workerData as {
  target: string;
  from: number;
  to: number;
  seed: string;
  skip: number[];
  progress: SharedArrayBuffer;
};
const cell = new Int32Array(progress);
const t = makeTargets()[target];
const result = await runCampaign(t, {
  n: to,
  from,
  seed,
  skip: new Set(skip),
  onInput: (i) => Atomics.store(cell, 0, i),
});
parentPort?.postMessage(result);

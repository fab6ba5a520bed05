/** Worker thread of write-corpus.ts: generates and writes its share of the episodes. */
import { parentPort, workerData } from 'node:worker_threads';
import type { EpisodeRef } from '../generate.ts';
import type { SimulatorParams } from '../params.ts';
import { writeEpisodes } from './write-corpus.ts';

const { params, outDir, refs } = workerData as {
  params: SimulatorParams;
  outDir: string;
  refs: EpisodeRef[];
};
try {
  await writeEpisodes(params, outDir, refs, (stats) => parentPort?.postMessage({ stats }));
  parentPort?.postMessage({ done: true });
} catch (e) {
  parentPort?.postMessage({ error: (e as Error).stack ?? String(e) });
}

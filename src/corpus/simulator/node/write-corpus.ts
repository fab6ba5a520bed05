/**
 * Generate a simulated corpus into a folder: each episode is generated, written with the corpus
 * writer (src/corpus/corpus-writer.ts) and dropped, so memory stays flat; optionally split over
 * worker threads (each worker regenerates its own episodes from the same params: same bytes).
 */
import { cpus } from 'node:os';
import { Worker } from 'node:worker_threads';
import { workerBootUrl } from '../../../core/node/worker-boot.ts';
import { writeCorpusMeta, writeEpisode } from '../../node/corpus-writer.ts';
import {
  corpusEpisodes,
  corpusMeta,
  type EpisodeRef,
  type EpisodeStats,
  episodeStats,
  generateEpisode,
} from '../generate.ts';
import type { SimulatorParams } from '../params.ts';

export interface WriteCorpusOptions {
  totalEpisodes?: number;
  subjects?: string[];
  /** Worker threads (default: 1 = in this thread; 0 = one per core). */
  workers?: number;
  onEpisode?: (done: number, total: number, stats: EpisodeStats) => void;
}

export interface WrittenCorpus {
  metaPath: string;
  stats: EpisodeStats[];
  meta: ReturnType<typeof corpusMeta>;
}

/** Generate and write the given episodes in this thread. */
export async function writeEpisodes(
  params: SimulatorParams,
  outDir: string,
  refs: EpisodeRef[],
  onEpisode?: (stats: EpisodeStats) => void,
): Promise<EpisodeStats[]> {
  const stats: EpisodeStats[] = [];
  for (const r of refs) {
    const { episode } = generateEpisode(params, r.subject, r.index);
    await writeEpisode(outDir, episode);
    const s = episodeStats(episode);
    stats.push(s);
    onEpisode?.(s);
  }
  return stats;
}

function runWorker(
  params: SimulatorParams,
  outDir: string,
  refs: EpisodeRef[],
  onEpisode: (s: EpisodeStats) => void,
): Promise<void> {
  return new Promise((resolve, reject) => {
    const w = new Worker(workerBootUrl(new URL('./corpus-worker.ts', import.meta.url)), {
      workerData: { params, outDir, refs },
    });
    w.on('message', (m: { stats?: EpisodeStats; done?: boolean; error?: string }) => {
      if (m.stats) onEpisode(m.stats);
      if (m.error) reject(new Error(m.error));
      if (m.done) resolve();
    });
    w.on('error', reject);
    w.on('exit', (code) => {
      if (code !== 0) reject(new Error(`corpus worker exited with code ${code}`));
      resolve();
    });
  });
}

export async function writeSimulatedCorpus(
  params: SimulatorParams,
  outDir: string,
  options: WriteCorpusOptions = {},
): Promise<WrittenCorpus> {
  const refs = corpusEpisodes(params, options);
  const nWorkers = Math.min(refs.length, options.workers === 0 ? cpus().length : (options.workers ?? 1));
  const byKey = new Map<string, EpisodeStats>();
  let done = 0;
  const record = (s: EpisodeStats) => {
    byKey.set(`${s.subject}/${s.id}`, s);
    options.onEpisode?.(++done, refs.length, s);
  };
  if (nWorkers <= 1) await writeEpisodes(params, outDir, refs, record);
  else {
    // Dealt round-robin so each worker gets a similar mix of subjects and durations.
    const shares: EpisodeRef[][] = Array.from({ length: nWorkers }, () => []);
    refs.forEach((r, i) => {
      shares[i % nWorkers].push(r);
    });
    await Promise.all(shares.map((s) => runWorker(params, outDir, s, record)));
  }
  const stats = refs.map((r) => byKey.get(`${r.subject}/${r.id}`)!);
  const meta = corpusMeta(params, stats);
  const metaPath = await writeCorpusMeta(outDir, meta);
  return { metaPath, stats, meta };
}

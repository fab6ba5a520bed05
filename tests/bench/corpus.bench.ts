/**
 * Simulated corpus generation (npm run corpus): the whole default corpus (259 episodes, written to a
 * temporary folder with 2 worker threads, as the CLI does), or 30 episodes with --quick.
 */
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { generateEpisode } from '../../src/corpus/simulator/generate.ts';
import { defaultParams } from '../../src/corpus/simulator/params.ts';
import { writeSimulatedCorpus } from '../../src/corpus/simulator/node/write-corpus.ts';
import { type Bench, timeIt } from './bench-api.ts';

const bench: Bench = async ({ quick }) => {
  const dir = mkdtempSync(path.join(tmpdir(), 'lm-corpus-bench-'));
  try {
    const params = defaultParams(1);
    const totalEpisodes = quick ? 30 : undefined;
    const { seconds, result } = await timeIt(() =>
      writeSimulatedCorpus(params, dir, { totalEpisodes, workers: 2 }),
    );
    const s = result.meta.summary;
    // One mid-length episode in this thread, generation only (no file writing).
    const one = await timeIt(() => generateEpisode(params, 's1', 0), 3);
    const oneSeconds = one.result.episode.audio.channels[0].length / 44100;
    return [
      {
        id: quick ? 'corpus.generate.quick.seconds' : 'corpus.generate.seconds',
        label: `${quick ? 'Quick' : 'Full'} simulated corpus (${s.episodes} episodes, ${s.totalDurationS.toFixed(0)} s audio), 2 workers`,
        value: seconds,
        unit: 's',
        better: 'lower',
        note: `${s.frames} motion frames; target: whole corpus under 60 s on 2 cores`,
      },
      {
        id: 'corpus.generate.per-episode.ms',
        label: 'Wall time per episode (generate + write), 2 workers',
        value: (seconds / s.episodes) * 1000,
        unit: 'ms',
        better: 'lower',
      },
      {
        id: 'corpus.generate.realtime-factor',
        label: `One episode generated in one thread (s1/ep001, ${oneSeconds.toFixed(2)} s): audio seconds per second`,
        value: oneSeconds / one.seconds,
        unit: 'x realtime',
        better: 'higher',
      },
    ];
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
};
export default bench;

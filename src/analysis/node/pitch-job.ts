/**
 * One job of the parallel pitch analysis (shared by the pool's threads, see parallel-analysis.ts):
 * the samples and the candidate arrays are on SharedArrayBuffers, and each thread claims chunks of
 * contiguous frames with Atomics.add and analyses them exactly as the single-thread pass does.
 */
import {
  analysePitchFrames,
  type PitchCandidates,
  type PitchFrameAnalyser,
  type PitchParams,
} from '../praat-pitch.ts';

/** One job as posted to every worker (typed arrays on SharedArrayBuffers). */
export interface PitchJob {
  id: number;
  x: Float64Array;
  fs: number;
  params: PitchParams;
  t1: number;
  globalPeak: number;
  candidates: PitchCandidates;
  chunkFrames: number;
  nChunks: number;
  /** [0]: next chunk to claim, [1]: chunks finished. */
  control: Int32Array;
}

export type PitchWorkerReply =
  | { kind: 'idle'; id: number; chunks: number }
  | { kind: 'error'; id: number; message: string };

/** Claims and analyses chunks of the job until none is left; returns how many it did. */
export function workOnPitchJob(job: PitchJob, analyser: PitchFrameAnalyser): number {
  const { control, chunkFrames, nChunks, candidates } = job;
  let done = 0;
  for (;;) {
    const c = Atomics.add(control, 0, 1);
    if (c >= nChunks) return done;
    const from = c * chunkFrames;
    const to = Math.min(candidates.nFrames, from + chunkFrames);
    analysePitchFrames(analyser, job.x, job.t1, job.globalPeak, candidates, from, to);
    Atomics.add(control, 1, 1);
    done++;
  }
}

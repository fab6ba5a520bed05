/**
 * Node-only worker body of the parallel pitch analysis (parallel-analysis.ts): works on each job it
 * is sent (pitch-job.ts) until no chunk is left, then says so. The analyser of each sampling rate
 * and setting is kept between jobs.
 */
import { parentPort } from 'node:worker_threads';
import { PitchFrameAnalyser, type PitchParams } from '../praat-pitch.ts';
import { type PitchJob, type PitchWorkerReply, workOnPitchJob } from './pitch-job.ts';

const analysers = new Map<string, PitchFrameAnalyser>();

function analyserFor(fs: number, params: PitchParams): PitchFrameAnalyser {
  const key = `${fs} ${JSON.stringify(params)}`;
  let a = analysers.get(key);
  if (!a) {
    if (analysers.size > 8) analysers.clear();
    a = new PitchFrameAnalyser(fs, params);
    analysers.set(key, a);
  }
  return a;
}

parentPort?.on('message', (job: PitchJob) => {
  let reply: PitchWorkerReply;
  try {
    const chunks = workOnPitchJob(job, analyserFor(job.fs, job.params));
    reply = { kind: 'idle', id: job.id, chunks };
  } catch (e) {
    reply = { kind: 'error', id: job.id, message: (e as Error).stack ?? String(e) };
  }
  parentPort?.postMessage(reply);
});

/**
 * Two reference "generators" every model must beat:
 * - still: the mean pose, constant (no motion at all);
 * - oscillator: per stream, a sine at the mean main frequency (PT, Table 1's extraction) with the mean
 *   PT amplitude around the mean pose, random phase per episode and stream.
 * The statistics come from the training subjects' real motion (what the models know) where the caller
 * has it (EvaluationOptions.baselineFrom), else from the test subject's: then they are oracles for
 * level, frequency and amplitude, and a metric that cannot rank them below the models measures little
 * beyond those.
 * A third reference, otherEpisode, is not a baseline to beat but a floor: the real motion of another
 * test episode of the same subject (the next one, looped or cut to length), i.e. what a perfect
 * generator of this subject's motion that ignores the episode's own audio would score.
 */
import type { Rng } from '../core/prng.ts';
import { N_STREAMS } from '../core/streams.ts';
import type { Motion } from '../core/types.ts';

export type BaselineName = 'still' | 'oscillator' | 'otherEpisode';
export const BASELINES: readonly BaselineName[] = ['still', 'oscillator', 'otherEpisode'];
/** The baselines that must score worse than every model. */
export const MUST_LOSE: readonly BaselineName[] = ['still', 'oscillator'];

/** Another episode's real motion, looped (or cut) to n frames. */
export function otherEpisodeMotion(source: Motion, nFrames: number): Motion {
  return {
    fps: source.fps,
    streams: source.streams.map((s) => Float64Array.from({ length: nFrames }, (_, k) => s[k % s.length])),
  };
}

/** Per-stream mean angle over all frames of the given motions. */
export function meanPose(motions: readonly Motion[]): number[] {
  const s = new Array<number>(N_STREAMS).fill(0);
  let n = 0;
  for (const m of motions) {
    for (let c = 0; c < N_STREAMS; c++) for (const v of m.streams[c]) s[c] += v;
    n += m.streams[0].length;
  }
  return s.map((v) => (n ? v / n : 0));
}

export function stillMotion(pose: readonly number[], nFrames: number, fps: number): Motion {
  return { fps, streams: pose.map((v) => new Float64Array(nFrames).fill(v)) };
}

export function oscillatorMotion(
  pose: readonly number[],
  freqHz: readonly number[],
  amplitude: readonly number[],
  nFrames: number,
  fps: number,
  rng: Rng,
): Motion {
  return {
    fps,
    streams: pose.map((mu, c) => {
      const phase = rng.uniform(0, 2 * Math.PI);
      const w = (2 * Math.PI * freqHz[c]) / fps;
      return Float64Array.from({ length: nFrames }, (_, k) => mu + amplitude[c] * Math.sin(w * k + phase));
    }),
  };
}

/**
 * Node-only: the offline analysis (features.ts analyseAudio) with Praat's pitch frames analysed on
 * several threads, as Praat does. Each frame's candidates depend only on the samples, the global
 * peak and the settings, so threads that analyse disjoint chunks of frames (pitch-job.ts) into
 * shared arrays produce exactly the candidates of the single-thread pass; the path finder then runs
 * once on all of them here. The result is the same as analyseAudio's bit for bit
 * (tests/analysis/parallel-analysis.test.ts). This thread computes the intensity while the workers
 * start on the pitch frames, then takes chunks too.
 */
import { availableParallelism } from 'node:os';
import { FPS } from '../../core/streams.ts';
import type { AudioData } from '../../core/types.ts';
import {
  type AudioAnalysis,
  analysisSettings,
  analyseAudio,
  dbToGrid,
  type FeatureOptions,
  mixToMono64,
  pitchToGrid,
  validateAudio,
} from '../features.ts';
import { shortTermGrid } from '../frame-grid.ts';
import { LAUGH_PITCH_CEILING, LAUGH_PITCH_FLOOR } from '../laugh-pitch-range.ts';
import { IntensityWindow, type IntensityTrack, praatIntensity } from '../praat-intensity.ts';
import {
  allocatePitchCandidates,
  globalPeakOf,
  PitchFrameAnalyser,
  pitchTrackFromCandidates,
} from '../praat-pitch.ts';
import { workOnPitchJob } from './pitch-job.ts';
import { PitchWorkerPool } from './pitch-worker-pool.ts';

export interface ParallelAnalysisOptions extends FeatureOptions {
  /**
   * Threads that analyse pitch frames, this one included: 1 is analyseAudio itself. Default: the
   * cores available (os.availableParallelism()), at most 8.
   */
  threads?: number;
  /**
   * Sounds shorter than this (seconds) are analysed by analyseAudio on this thread: for them a job's
   * fixed costs (copying the samples, messages) outweigh the gain. Default 1 s.
   */
  minParallelSeconds?: number;
  /** The worker pool (threads - 1 workers are used); default: a shared pool made on first use. */
  pool?: PitchWorkerPool;
  /**
   * Whether this thread takes pitch chunks too once the intensity is done (default true). false
   * leaves all pitch frames to the workers (the tests use it to check the workers' frames).
   */
  mainThreadWorks?: boolean;
}

const DEFAULT_MIN_PARALLEL_SECONDS = 1;

function defaultAnalysisThreads(): number {
  return Math.max(1, Math.min(8, availableParallelism()));
}

const sharedPools = new Map<number, PitchWorkerPool>();

/** The shared pool of `workers` workers (made, or remade after a failure, on demand). */
export function sharedPitchPool(workers: number): PitchWorkerPool {
  let pool = sharedPools.get(workers);
  if (!pool?.usable) {
    pool = new PitchWorkerPool(workers);
    sharedPools.set(workers, pool);
  }
  return pool;
}

/** Terminates the shared pools (their idle workers do not keep the process alive anyway). */
export async function closeSharedPitchPools(): Promise<void> {
  const pools = [...sharedPools.values()];
  sharedPools.clear();
  await Promise.all(pools.map((p) => p.close()));
}

/**
 * features.ts mixToMono64, written straight into a
 * SharedArrayBuffer that the workers read.
 */
function mixToSharedMono(audio: AudioData): Float64Array {
  return mixToMono64(audio, new Float64Array(new SharedArrayBuffer(8 * audio.channels[0].length)));
}

/** analyseAudio's result (same options, same values bit for bit), with the pitch frames on `threads` threads. */
export async function analyseAudioParallel(
  audio: AudioData,
  options: ParallelAnalysisOptions = {},
): Promise<AudioAnalysis> {
  const { threads: t, minParallelSeconds, pool: givenPool, mainThreadWorks, ...featureOptions } = options;
  const threads = t ?? (givenPool ? givenPool.size + 1 : defaultAnalysisThreads());
  if (!(Number.isInteger(threads) && threads >= 1))
    throw new RangeError(`threads must be an integer >= 1, got ${threads}`);
  const source = featureOptions.source ?? 'audio';
  validateAudio(audio, source);
  const fs = audio.sampleRate;
  const nSamples = audio.channels[0].length;
  const fps = featureOptions.fps ?? FPS;
  const minSeconds = minParallelSeconds ?? DEFAULT_MIN_PARALLEL_SECONDS;
  if (threads === 1 || !(fps > 0) || nSamples / fs < minSeconds) return analyseAudio(audio, featureOptions);

  // The same settings as analyseAudio (features.ts).
  const dt = 1 / fps;
  const pitchParams = {
    ...featureOptions.pitch,
    timeStep: dt,
    pitchFloor: featureOptions.pitchFloor ?? LAUGH_PITCH_FLOOR,
    pitchCeiling: featureOptions.pitchCeiling ?? LAUGH_PITCH_CEILING,
  };
  const intensityParams = { ...featureOptions.intensity, timeStep: dt };
  const analyser = new PitchFrameAnalyser(fs, pitchParams);
  const grid = shortTermGrid(nSamples, fs, analyser.windowDuration, dt);
  const iWindow = new IntensityWindow(fs, intensityParams).windowDuration;
  // No frames (sounds shorter than a window) take analyseAudio's special cases.
  if (grid.nFrames === 0 || shortTermGrid(nSamples, fs, iWindow, dt).nFrames === 0)
    return analyseAudio(audio, featureOptions);

  const pool = givenPool ?? sharedPitchPool(threads - 1);
  if (pool.size !== threads - 1)
    throw new RangeError(`threads = ${threads} needs a pool of ${threads - 1} workers, got ${pool.size}`);
  const x = mixToSharedMono(audio);
  const nFrames = grid.nFrames;
  const candidates = allocatePitchCandidates(
    nFrames,
    analyser.maxCandidates,
    (b) => new SharedArrayBuffer(b),
  );
  // About 8 chunks per thread: quiet frames are cheap, so the chunks are claimed as threads get free.
  const chunkFrames = Math.max(16, Math.ceil(nFrames / (8 * threads)));
  let intensity: IntensityTrack | null = null;
  await pool.run(
    {
      x,
      fs,
      params: analyser.params,
      t1: grid.t1,
      globalPeak: globalPeakOf(x),
      candidates,
      chunkFrames,
      nChunks: Math.ceil(nFrames / chunkFrames),
      control: new Int32Array(new SharedArrayBuffer(8)),
    },
    () => {
      intensity = praatIntensity(x, fs, intensityParams);
    },
    (job) => {
      if (mainThreadWorks !== false) workOnPitchJob(job, analyser);
    },
  );
  const pitch = pitchTrackFromCandidates(candidates, grid.t1, dt, analyser.params, analyser.ceiling);
  // Plain (unshared) arrays in the result, like analyseAudio's.
  pitch.intensity = candidates.intensity.slice();
  const it = intensity as unknown as IntensityTrack;
  const nMotion = Math.max(0, Math.round((nSamples / fs) * fps));
  return {
    sampleRate: fs,
    duration: nSamples / fs,
    pitch,
    intensity: it,
    features: { fps, pitchHz: pitchToGrid(pitch, nMotion, fps), energyDb: dbToGrid(it, nMotion, fps) },
    mono: x,
    settings: analysisSettings(featureOptions),
  };
}

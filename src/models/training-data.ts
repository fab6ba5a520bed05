/**
 * Cutting corpus episodes into per-generator training sequences (paper section 3, "Animation Generator":
 * each (phoneme, intensity) model learns from the motion recorded during that phoneme). Consecutive
 * phones of the same generator are merged, as the paper merges repeated phonemes (section 2).
 */
import { generatorKey, type GeneratorKey } from '../core/phonemes.ts';
import { N_STREAMS } from '../core/streams.ts';
import type { AudioFeatures, Episode, PhoneSegment } from '../core/types.ts';
import { CONTEXT_DIM, contextFeatures, type FeatureNormalization } from './context-features.ts';
import { POSTURE_WINDOW, splitPosture } from './posture.ts';

export interface TrainingSegment {
  key: GeneratorKey;
  subject: string;
  episode: string;
  /** First motion frame of the segment. */
  start: number;
  /** motion[c] = T values of stream c's SHAKE (degrees, the angle minus its posture; posture.ts). */
  motion: Float64Array[];
  /** posture[c] = T values of stream c's slow posture (degrees); motion + posture = the recorded angle. */
  posture: Float64Array[];
  /** Context vectors phi_t, T * CONTEXT_DIM. */
  phi: Float64Array;
  /**
   * crossings[c] = dead-band mean crossings of stream c's shake that happen in this segment's frames, the
   * hysteresis run over the whole episode (so short segments do not lose the crossings they contain;
   * shakeCrossings). Training uses them for the loop's prior duration (validation.ts shakeCycleFrames).
   */
  crossings: number[];
}

/**
 * Frames at which a zero-mean signal crosses from below -h to above h or back (Schmitt trigger), with
 * h = 3 x its sensor-noise sd estimated from second differences (white noise e: var(e_{t+1} - 2 e_t +
 * e_{t-1}) = 6 var(e); median-based, so the shake itself barely counts), so noise makes no crossings.
 */
export function shakeCrossings(y: ArrayLike<number>): Int32Array {
  const d2: number[] = [];
  for (let t = 1; t < y.length - 1; t++) d2.push(Math.abs(y[t + 1] - 2 * y[t] + y[t - 1]));
  if (d2.length === 0) return new Int32Array(0);
  d2.sort((a, b) => a - b);
  const h = (3 * d2[Math.floor(d2.length / 2)]) / 0.6745 / Math.sqrt(6);
  const out: number[] = [];
  let side = 0;
  for (let t = 0; t < y.length; t++) {
    const s = y[t] > h ? 1 : y[t] < -h ? -1 : 0;
    if (s === 0) continue;
    if (side !== 0 && s !== side) out.push(t);
    side = s;
  }
  return Int32Array.from(out);
}

/** Phone segments -> generator runs with frame bounds [a, b) on the `fps` grid, merged when the key repeats. */
export function generatorRuns(
  phones: readonly PhoneSegment[],
  fps: number,
  nFrames: number,
): { key: GeneratorKey; a: number; b: number }[] {
  const runs: { key: GeneratorKey; a: number; b: number }[] = [];
  const sorted = [...phones].sort((x, y) => x.start - y.start);
  for (const p of sorted) {
    const key = generatorKey(p.label, p.intensity);
    const a = Math.max(0, Math.min(nFrames, Math.round(p.start * fps)));
    const b = Math.max(0, Math.min(nFrames, Math.round(p.end * fps)));
    if (b <= a) continue;
    const last = runs[runs.length - 1];
    if (last && last.key === key && a <= last.b) last.b = Math.max(last.b, b);
    else runs.push({ key, a, b });
  }
  return runs;
}

/** Training sequences of one episode, given its features on the motion grid. Segments shorter than minFrames are dropped. */
export function cutEpisode(
  episode: Episode,
  features: AudioFeatures,
  norm: FeatureNormalization,
  minFrames = 2,
  postureWindow = POSTURE_WINDOW,
): TrainingSegment[] {
  const nFrames = episode.motion.streams[0]?.length ?? 0;
  const out: TrainingSegment[] = [];
  const split = episode.motion.streams.slice(0, N_STREAMS).map((y) => splitPosture(y, postureWindow));
  const cross = split.map((sp) => shakeCrossings(sp.shake));
  for (const run of generatorRuns(episode.phones, episode.motion.fps, nFrames)) {
    if (run.b - run.a < minFrames) continue;
    const motion: Float64Array[] = [];
    const posture: Float64Array[] = [];
    for (let c = 0; c < N_STREAMS; c++) {
      motion.push(split[c].shake.slice(run.a, run.b));
      posture.push(split[c].posture.slice(run.a, run.b));
    }
    out.push({
      key: run.key,
      subject: episode.subject,
      episode: episode.id,
      start: run.a,
      motion,
      posture,
      phi: contextFeatures(features, norm, run.a, run.b),
      crossings: cross.map((cr) => cr.filter((t) => t >= run.a && t < run.b).length),
    });
  }
  return out;
}

/** phi as one vector per frame (views, no copy), the layout of the coupled model's API. */
export function phiRows(phi: Float64Array, T: number, D = CONTEXT_DIM): Float64Array[] {
  return Array.from({ length: T }, (_, t) => phi.subarray(t * D, (t + 1) * D));
}

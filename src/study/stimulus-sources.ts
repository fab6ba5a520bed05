/**
 * Where a condition's stimulus comes from: a registry of sources, each making the motion (and, for a
 * source that makes its own sound, the audio) of one stimulus from an episode. 'recorded' is the
 * episode's own motion; 'synthesized' is a bundle model driven by the episode's phones, pitch and
 * energy. A mismatched condition (`mismatched: true`) is made for another episode (the donor, chosen
 * by prepare) and cut to the sample's length with fitMotionLength. A new source (e.g. a generated laugh,
 * sound and motion from one plan) registers here and is named by a design's condition.
 */
import type { AudioData, AudioFeatures, Episode, Motion } from '../core/types.ts';
import type { Bundle, ModelType } from '../models/bundle.ts';
import { synthesize } from '../synthesis/synthesize.ts';
import type { StimulusSourceSpec } from './designs/index.ts';

export interface SourceInput {
  bundle: Bundle;
  /** The episode the stimulus is made for (the sample's own, or the donor of a mismatched one). */
  episode: Episode;
  features: AudioFeatures;
  seed: number;
  spec: StimulusSourceSpec;
}

export interface SourceOutput {
  motion: Motion;
  /** Its own sound; absent: the stimulus plays the sample's audio. */
  audio?: AudioData;
}

export interface StimulusSource {
  kind: string;
  make(input: SourceInput): SourceOutput;
}

const sources = new Map<string, StimulusSource>();

export function registerStimulusSource(s: StimulusSource): void {
  sources.set(s.kind, s);
}

export function stimulusSource(kind: string): StimulusSource {
  const s = sources.get(kind);
  if (!s)
    throw new RangeError(`unknown stimulus source "${kind}" (registered: ${[...sources.keys()].join(', ')})`);
  return s;
}

registerStimulusSource({ kind: 'recorded', make: ({ episode }) => ({ motion: episode.motion }) });
registerStimulusSource({
  kind: 'synthesized',
  make: ({ bundle, episode, features, seed, spec }) => {
    if (!spec.model) throw new RangeError('stimulus source "synthesized": the condition names no model');
    return {
      motion: synthesize(
        bundle,
        { phones: episode.phones, features },
        { model: spec.model as ModelType, seed },
      ),
    };
  },
});

/** The motion cut to `frames` frames; a shorter one holds its last frame to the end. */
export function fitMotionLength(m: Motion, frames: number): Motion {
  return {
    fps: m.fps,
    streams: m.streams.map((s) => {
      const out = new Float64Array(frames);
      out.set(s.subarray(0, Math.min(frames, s.length)));
      if (s.length > 0) out.fill(s[s.length - 1], Math.min(frames, s.length));
      return out;
    }),
  };
}

/**
 * The donor for a mismatched stimulus of `target`: an episode long enough to cut (the shortest such, so
 * the cut removes least; one not in `avoid`, the study's own samples whose motion a participant may
 * also see matched, first) before one that must hold its last frame (the longest such, so the held,
 * frozen tail is shortest, whether or not it is a sample). Ties go to the lower id.
 */
export function chooseDonor<T extends { id: string; durationS: number }>(
  target: T,
  episodes: readonly T[],
  avoid: ReadonlySet<string> = new Set(),
): T | null {
  const rank = (e: T): [number, number, number] => {
    const short = e.durationS < target.durationS ? 1 : 0;
    return short ? [1, -e.durationS, avoid.has(e.id) ? 1 : 0] : [0, avoid.has(e.id) ? 1 : 0, e.durationS];
  };
  const others = episodes.filter((e) => e.id !== target.id);
  others.sort((a, b) => {
    const ra = rank(a);
    const rb = rank(b);
    for (let k = 0; k < 3; k++) if (ra[k] !== rb[k]) return ra[k] - rb[k];
    return a.id < b.id ? -1 : a.id > b.id ? 1 : 0;
  });
  return others[0] ?? null;
}

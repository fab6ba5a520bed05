/**
 * The floor of Table 1 on a simulated corpus. Every take of a laugh differs: the same laugh (plan,
 * respiratory drive, subject style) laughed again moves differently, because part of the motion (the
 * body's random pushes, sway, saccades, each bout's side) does not come from the sound. Scoring such a
 * second take against the first with the paper's errors (table1.ts: per episode, realization means, then
 * |x_s - x_h| / x_h) gives what a perfect model of the subject would score: no model driven by the audio
 * can do better on average. Only a simulator can give second takes, so this needs the corpus's
 * generator (simulator/generate.ts episodeTakes).
 */
import { N_STREAMS, STREAMS } from '../core/streams.ts';
import type { Motion, PhoneSegment } from '../core/types.ts';
import {
  analyseMotion,
  DEFAULT_PT,
  DEFAULT_WINDOW,
  episodeErrors,
  type MeanStd,
  meanStd,
  type PtSettings,
  realizations,
  type WindowOptions,
} from './table1.ts';

export interface EpisodeTakes {
  phones: readonly PhoneSegment[];
  /** The take the corpus holds. */
  motion: Motion;
  /** Other takes of the same laugh. */
  redrawn: readonly Motion[];
}

export interface Table1Floor {
  episodes: number;
  /** Scored pairs (episodes x other takes). */
  pairs: number;
  frequency: MeanStd;
  amplitude: MeanStd;
  energy: MeanStd;
  /** Per stream: mean [frequency, amplitude, energy] error over the pairs. */
  perStream: Record<string, [number, number, number]>;
}

export function table1Floor(
  takes: Iterable<EpisodeTakes>,
  opts: { window?: WindowOptions; pt?: PtSettings } = {},
): Table1Floor {
  const errs = { frequency: [] as number[], amplitude: [] as number[], energy: [] as number[] };
  const stream = Array.from({ length: N_STREAMS }, () => [[], [], []] as number[][]);
  let episodes = 0;
  for (const ep of takes) {
    episodes++;
    const set = realizations(
      ep.phones,
      ep.motion.streams[0].length,
      ep.motion.fps,
      opts.window ?? DEFAULT_WINDOW,
    );
    const real = analyseMotion(ep.motion, set, opts.pt ?? DEFAULT_PT);
    for (const m of ep.redrawn) {
      const e = episodeErrors(real, analyseMotion(m, set, opts.pt ?? DEFAULT_PT));
      errs.frequency.push(e.frequency);
      errs.amplitude.push(e.amplitude);
      errs.energy.push(e.energy);
      e.perStream.forEach((v, c) => {
        for (let k = 0; k < 3; k++) if (Number.isFinite(v[k])) stream[c][k].push(v[k]);
      });
    }
  }
  const perStream: Table1Floor['perStream'] = {};
  STREAMS.forEach((name, c) => {
    perStream[name] = stream[c].map((v) => meanStd(v).mean) as [number, number, number];
  });
  return {
    episodes,
    pairs: errs.frequency.length,
    frequency: meanStd(errs.frequency),
    amplitude: meanStd(errs.amplitude),
    energy: meanStd(errs.energy),
    perStream,
  };
}

/**
 * Plot of simulated episodes: audio energy envelope with the phone timeline (colour = phone,
 * opacity = intensity), the generated F0, torso angles and head angles, on one time axis per episode.
 */
import { PHONE_COLOUR_SCALE } from './phone-colours.ts';
import { STREAMS } from '../core/streams.ts';
import type { Episode } from '../core/types.ts';
import type { TopLevelSpec } from 'vega-lite';

export interface PlottedEpisode {
  episode: Episode;
  /** Generated F0 at the motion frame rate (0 = unvoiced), optional. */
  f0?: Float64Array;
}

/** Energy envelope in dB (10 log10 mean square over `frameS` frames). */
function energyEnvelopeDb(
  samples: Float32Array,
  sampleRate: number,
  frameS = 0.008,
): { t: number; db: number }[] {
  const hop = Math.max(1, Math.round(frameS * sampleRate));
  const out: { t: number; db: number }[] = [];
  for (let i = 0; i + hop <= samples.length; i += hop) {
    let e = 0;
    for (let j = i; j < i + hop; j++) e += samples[j] * samples[j];
    out.push({ t: (i + hop / 2) / sampleRate, db: Math.max(-80, 10 * Math.log10(e / hop + 1e-12)) });
  }
  return out;
}

const WIDTH = 1100;
function episodePanel(p: PlottedEpisode, title: string) {
  const e = p.episode;
  const fs = e.audio.sampleRate;
  const env = energyEnvelopeDb(e.audio.channels[0], fs);
  const phones = e.phones.map((s) => ({
    start: s.start,
    end: s.end,
    phone: s.label,
    intensity: s.intensity ?? 'none',
  }));
  const xDomain = [0, e.audio.channels[0].length / fs];
  // The phone timeline's bars span [start, end] on the episode's time axis.
  const phoneSpan = {
    x: { field: 'start', type: 'quantitative', scale: { domain: xDomain, nice: false }, title: null },
    x2: { field: 'end' },
  } as const;
  const x = {
    field: 't',
    type: 'quantitative',
    title: 'time (s)',
    scale: { domain: xDomain, nice: false },
  } as const;
  const angles: { t: number; angle: string; deg: number }[] = [];
  const step = 2;
  for (let k = 0; k < STREAMS.length; k++) {
    const s = e.motion.streams[k];
    for (let i = 0; i < s.length; i += step)
      angles.push({ t: i / e.motion.fps, angle: STREAMS[k], deg: s[i] });
  }
  const f0: { t: number; f0: number }[] = [];
  if (p.f0)
    for (let i = 0; i < p.f0.length; i++) if (p.f0[i] > 0) f0.push({ t: i / e.motion.fps, f0: p.f0[i] });
  const anglePanel = (prefix: string, height: number) => ({
    width: WIDTH,
    height,
    data: { values: angles.filter((a) => a.angle.startsWith(prefix)) },
    mark: { type: 'line', strokeWidth: 1 },
    encoding: {
      x,
      y: { field: 'deg', type: 'quantitative', title: `${prefix} (deg)`, scale: { zero: false } },
      color: { field: 'angle', type: 'nominal', scale: { scheme: prefix === 'head' ? 'set1' : 'dark2' } },
    },
  });
  return {
    title: { text: title, anchor: 'start' },
    resolve: { scale: { color: 'independent' } },
    vconcat: [
      {
        width: WIDTH,
        height: 110,
        layer: [
          {
            data: { values: phones },
            mark: { type: 'rect', y: 0, y2: 14 },
            encoding: {
              ...phoneSpan,
              color: {
                field: 'phone',
                type: 'nominal',
                scale: PHONE_COLOUR_SCALE,
                legend: { columns: 2 },
              },
            },
          },
          {
            data: { values: phones.filter((s) => s.intensity === 'high') },
            mark: { type: 'rect', y: 16, y2: 22, color: '#111' },
            encoding: {
              ...phoneSpan,
            },
          },
          {
            data: { values: env },
            mark: { type: 'line', strokeWidth: 0.8, color: '#333' },
            encoding: {
              x,
              y: {
                field: 'db',
                type: 'quantitative',
                title: 'energy dB (black bar: high)',
                scale: { domain: [-80, 0] },
              },
            },
          },
        ],
      },
      {
        width: WIDTH,
        height: 70,
        data: { values: f0 },
        mark: { type: 'point', size: 4, filled: true, color: '#c03' },
        encoding: { x, y: { field: 'f0', type: 'quantitative', title: 'F0 (Hz)', scale: { zero: false } } },
      },
      anglePanel('torso', 110),
      anglePanel('head', 110),
    ],
  };
}

export function episodesPlotSpec(episodes: PlottedEpisode[], title: string): TopLevelSpec {
  return {
    $schema: 'https://vega.github.io/schema/vega-lite/v6.json',
    title,
    config: { font: 'DejaVu Sans', view: { stroke: null } },
    resolve: { scale: { color: 'independent', opacity: 'independent' } },
    vconcat: episodes.map((p) => episodePanel(p, `${p.episode.subject}/${p.episode.id}`)),
  } as unknown as TopLevelSpec;
}

import type { AudioFeatures } from '../core/types.ts';
import { centredMovingAverage } from './moving-average.ts';
import { median } from '../core/median.ts';

/**
 * Does this sound look like laughter? A small detector on the features every consumer already has
 * (pitch and energy at 125 fps), independent of the phone recognizer's weights. A laugh is a train
 * of pulses: its energy rises and falls by several dB about 4-5 times a second, slower towards the
 * end of a bout (../shared/laughter-facts.md), regularly enough that the level's autocorrelation
 * peaks at 2.5-7 Hz, and its pitch moves. Steady noise has neither depth nor rhythm; a tone or music
 * is voiced at a steady level (a tremolo has the rhythm but stays on one note); speech has the depth
 * but not the regular rhythm. Thresholds were set on the demo's simulated samples, the four
 * real laughs in ../shared/real-laughs, the speech before the laugh in one of them, pink noise and
 * tones (tests/analysis/laughter-check.test.ts); no real speech or music corpus was available.
 *
 * Each window of `windowSeconds` (every `hopSeconds`) with enough sounding frames is scored; the
 * laugh fraction is the share of sounding windows that pass all three tests (rhythm, depth, pitch).
 */
export interface LaughterCheckOptions {
  /** Window length and hop (s). */
  windowSeconds: number;
  hopSeconds: number;
  /** A frame sounds when its level is within this many dB of the loud level (95th percentile). */
  rangeDb: number;
  /** A window is scored when at least this share of its frames sound. */
  minSounding: number;
  /** Pulse band (Hz) of the level's autocorrelation peak. */
  pulseMinHz: number;
  pulseMaxHz: number;
  /** The level is high-passed by subtracting its moving average over this span (s) first. */
  detrendSeconds: number;
  /** A laugh-like window: autocorrelation peak in the pulse band at least this ... */
  minPulse: number;
  /** ... the level's standard deviation (dB, after the high-pass) at least this ... */
  minDepthDb: number;
  /** ... and its pitch moving: a window with voiced frames all on one note (sd of the pitch in semitones below this) is a tone. */
  minPitchSpread: number;
  /** Verdicts: laughter from this laugh fraction on, 'partly' from `partlyFraction`. */
  laughterFraction: number;
  partlyFraction: number;
}

const LAUGHTER_CHECK_DEFAULTS: LaughterCheckOptions = {
  windowSeconds: 1.2,
  hopSeconds: 0.4,
  rangeDb: 30,
  minSounding: 0.25,
  pulseMinHz: 2.5,
  pulseMaxHz: 7,
  detrendSeconds: 0.5,
  minPulse: 0.2,
  minDepthDb: 3,
  minPitchSpread: 0.5,
  laughterFraction: 0.5,
  partlyFraction: 0.2,
};

export type LaughterVerdict = 'laughter' | 'partly' | 'not-laughter' | 'silence';
/** What a sound that is not laughter looks like instead. */
export type NonLaughKind = 'noise' | 'tone-or-music' | 'speech-or-other';

export interface LaughterCheck {
  verdict: LaughterVerdict;
  /** Share of the scored (sounding) windows that look like laughter, 0..1. */
  laughFraction: number;
  /** Seconds covered by scored windows' hops (sounding time, roughly). */
  soundingSeconds: number;
  /** When the verdict is not 'laughter': the closest description of the rest. */
  kind: NonLaughKind | null;
  /** Medians over the scored windows (what the verdict rests on). */
  pulse: number;
  depthDb: number;
  voiced: number;
  /** Per scored window: start time (s) and whether it looks like laughter. */
  windows: { t: number; laugh: boolean }[];
}

function percentile(a: Float64Array, p: number): number {
  const s = Float64Array.from(a).sort();
  return s[Math.min(s.length - 1, Math.max(0, Math.round(p * (s.length - 1))))];
}

/** Level minus its centred moving average over `half` frames each side. */
function highPass(x: Float64Array, half: number): Float64Array {
  const trend = centredMovingAverage(x, half);
  return Float64Array.from(x, (v, i) => v - trend[i]);
}

/** Peak normalized autocorrelation of x[a..b) over lags [l0, l1]. */
function pulsePeak(x: Float64Array, a: number, b: number, l0: number, l1: number): number {
  let mean = 0;
  for (let i = a; i < b; i++) mean += x[i];
  mean /= b - a;
  let best = -1;
  for (let lag = l0; lag <= l1 && lag < b - a - 1; lag++) {
    let sxy = 0;
    let sxx = 0;
    let syy = 0;
    for (let i = a; i + lag < b; i++) {
      const u = x[i] - mean;
      const v = x[i + lag] - mean;
      sxy += u * v;
      sxx += u * u;
      syy += v * v;
    }
    const r = sxx > 0 && syy > 0 ? sxy / Math.sqrt(sxx * syy) : 0;
    if (r > best) best = r;
  }
  return Math.max(0, best);
}

export function checkLaughter(
  features: Pick<AudioFeatures, 'fps' | 'pitchHz' | 'energyDb'>,
  options: Partial<LaughterCheckOptions> = {},
): LaughterCheck {
  const o = { ...LAUGHTER_CHECK_DEFAULTS, ...options };
  const { fps, energyDb, pitchHz } = features;
  const n = energyDb.length;
  const empty: LaughterCheck = {
    verdict: 'silence',
    laughFraction: 0,
    soundingSeconds: 0,
    kind: null,
    pulse: 0,
    depthDb: 0,
    voiced: 0,
    windows: [],
  };
  if (n < 4) return empty;
  const loud = percentile(energyDb, 0.95);
  // Digital silence (-300 dB) and anything far below the loud level count as quiet.
  const floor = Math.max(loud - o.rangeDb, -250);
  const level = Float64Array.from(energyDb, (v) => Math.max(v, floor));
  const hp = highPass(level, Math.max(1, Math.round((o.detrendSeconds * fps) / 2)));
  const win = Math.max(8, Math.round(o.windowSeconds * fps));
  const hop = Math.max(1, Math.round(o.hopSeconds * fps));
  const l0 = Math.max(1, Math.floor(fps / o.pulseMaxHz));
  const l1 = Math.ceil(fps / o.pulseMinHz);
  const pulses: number[] = [];
  const depths: number[] = [];
  const voicings: number[] = [];
  const oneNotes: boolean[] = [];
  const windows: { t: number; laugh: boolean }[] = [];
  const starts: number[] = [];
  for (let a = 0; ; a += hop) {
    starts.push(a);
    if (a + win >= n) break;
  }
  for (const a of starts) {
    const b = Math.min(n, a + win);
    let sounding = 0;
    let voiced = 0;
    let st = 0;
    let st2 = 0;
    let s = 0;
    let ss = 0;
    for (let i = a; i < b; i++) {
      s += hp[i];
      ss += hp[i] * hp[i];
      if (energyDb[i] > floor) {
        sounding++;
        if (pitchHz[i] > 0) {
          voiced++;
          const semis = 12 * Math.log2(pitchHz[i] / 100);
          st += semis;
          st2 += semis * semis;
        }
      }
    }
    if (sounding < o.minSounding * (b - a)) continue;
    const m = s / (b - a);
    const depth = Math.sqrt(Math.max(0, ss / (b - a) - m * m));
    const pulse = pulsePeak(hp, a, b, l0, l1);
    const v = voiced / sounding;
    const spread =
      voiced > 1 ? Math.sqrt(Math.max(0, st2 / voiced - (st / voiced) ** 2)) : Number.POSITIVE_INFINITY;
    const oneNote = voiced >= 10 && spread < o.minPitchSpread;
    pulses.push(pulse);
    depths.push(depth);
    voicings.push(v);
    oneNotes.push(oneNote);
    windows.push({ t: a / fps, laugh: pulse >= o.minPulse && depth >= o.minDepthDb && !oneNote });
  }
  if (windows.length === 0) return empty;
  const laughFraction = windows.filter((w) => w.laugh).length / windows.length;
  const pulse = median(pulses, 0);
  const depthDb = median(depths, 0);
  const voiced = median(voicings, 0);
  const verdict: LaughterVerdict =
    laughFraction >= o.laughterFraction
      ? 'laughter'
      : laughFraction >= o.partlyFraction
        ? 'partly'
        : 'not-laughter';
  let kind: NonLaughKind | null = null;
  if (verdict !== 'laughter') {
    const rest = windows.map((w, i) => (w.laugh ? -1 : i)).filter((i) => i >= 0);
    const restVoiced = median(
      rest.map((i) => voicings[i]),
      0,
    );
    const restDepth = median(
      rest.map((i) => depths[i]),
      0,
    );
    // Noise: unvoiced and steady; a tone or music: voiced and steady; speech: voiced, with syllables.
    kind =
      restVoiced < 0.15 && restDepth < o.minDepthDb * 1.5
        ? 'noise'
        : (restVoiced > 0.8 && restDepth < o.minDepthDb * 1.5) ||
            rest.filter((i) => oneNotes[i]).length > rest.length / 2
          ? 'tone-or-music'
          : 'speech-or-other';
  }
  return {
    verdict,
    laughFraction,
    soundingSeconds: windows.length * Math.min(o.hopSeconds, n / fps),
    kind,
    pulse,
    depthDb,
    voiced,
    windows,
  };
}

/** One sentence for the page and the CLI. */
export function describeLaughterCheck(c: LaughterCheck): string {
  const pct = `${Math.round(c.laughFraction * 100)}%`;
  const kind =
    c.kind === 'noise'
      ? 'noise'
      : c.kind === 'tone-or-music'
        ? 'a steady tone or music'
        : 'speech or another sound';
  switch (c.verdict) {
    case 'silence':
      return 'Laughter check: the sound is (nearly) silent.';
    case 'laughter':
      return `Laughter check: ${pct} of the sound looks like laughter.`;
    case 'partly':
      return `Laughter check: only ${pct} of the sound looks like laughter; the rest looks like ${kind}.`;
    default:
      return `Laughter check: this does not look like laughter (${pct} of it does; it looks like ${kind}). The motion is what the models make of it, not a laugh.`;
  }
}

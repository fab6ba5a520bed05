import { spawnSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { mkdtempSync, readdirSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { FormatError } from '../../src/core/errors.ts';
import { PHONES } from '../../src/core/phonemes.ts';
import { STREAMS } from '../../src/core/streams.ts';
import type { Episode } from '../../src/core/types.ts';
import { readCorpus } from '../../src/corpus/node/corpus-reader.ts';
import { writeEpisode } from '../../src/corpus/node/corpus-writer.ts';
import { corpusEpisodes, generateEpisode, planOf } from '../../src/corpus/simulator/generate.ts';
import { transcribe } from '../../src/corpus/simulator/laugh-structure.ts';
import {
  addLagSums,
  type EpisodeMotionStats,
  energyDb,
  episodeMotionStats,
  type LagSums,
  lagSums,
  MAX_LAG_S,
  type MotionSummary,
  peakCorrelation,
  poolMotion,
  velocity,
} from '../../src/corpus/simulator/motion-stats.ts';
import {
  defaultParams,
  mergeParams,
  type SimulatorParams,
  validateParams,
} from '../../src/corpus/simulator/params.ts';
import { STYLES, styleParams } from '../../src/corpus/simulator/styles.ts';
import { writeSimulatedCorpus } from '../../src/corpus/simulator/node/write-corpus.ts';
import { encodeWav } from '../../src/formats/wav.ts';

const N_EPISODES = 12;
let dirA: string;
let dirB: string;
let episodes: Episode[];
let meta: Record<string, unknown>;

const mean = (a: ArrayLike<number>) => {
  let s = 0;
  for (let i = 0; i < a.length; i++) s += a[i];
  return a.length ? s / a.length : Number.NaN;
};
const median = (a: number[]) => {
  const b = [...a].sort((x, y) => x - y);
  return b.length ? (b[(b.length - 1) >> 1] + b[b.length >> 1]) / 2 : Number.NaN;
};

function listFiles(dir: string): string[] {
  return readdirSync(dir, { recursive: true, withFileTypes: true })
    .filter((d) => d.isFile())
    .map((d) => path.relative(dir, path.join(d.parentPath, d.name)))
    .sort();
}

/** Mean power in dB of samples [t0, t1). */
function segmentDb(x: Float32Array, fs: number, t0: number, t1: number): number {
  const a = Math.max(0, Math.round(t0 * fs));
  const b = Math.min(x.length, Math.round(t1 * fs));
  let e = 0;
  for (let i = a; i < b; i++) e += x[i] * x[i];
  return 10 * Math.log10(e / Math.max(1, b - a) + 1e-15);
}

/** Audio energy envelope (linear rms) on the motion frame grid. */
function rmsEnvelope(x: Float32Array, fs: number, fps: number, frames: number): Float64Array {
  const out = new Float64Array(frames);
  const half = Math.round(0.012 * fs);
  for (let k = 0; k < frames; k++) {
    const c = Math.round((k / fps) * fs);
    let e = 0;
    let n = 0;
    for (let i = Math.max(0, c - half); i < Math.min(x.length, c + half); i++) {
      e += x[i] * x[i];
      n++;
    }
    out[k] = Math.sqrt(e / Math.max(1, n));
  }
  return out;
}

/** Pitch of a segment by normalised autocorrelation (75-1000 Hz), independent of the generator. */
function autocorrPitch(x: Float32Array, fs: number, t0: number, t1: number): number {
  const a = Math.round(t0 * fs);
  const b = Math.round(t1 * fs);
  const minLag = Math.floor(fs / 1000);
  const maxLag = Math.ceil(fs / 75);
  let best = 0;
  let bestLag = 0;
  const r = new Float64Array(maxLag + 2);
  for (let lag = minLag; lag <= maxLag + 1 && lag < b - a; lag++) {
    let s = 0;
    let ea = 0;
    let eb = 0;
    for (let i = a; i + lag < b; i++) {
      s += x[i] * x[i + lag];
      ea += x[i] * x[i];
      eb += x[i + lag] * x[i + lag];
    }
    r[lag] = s / Math.sqrt(ea * eb + 1e-30);
  }
  // First strong peak (avoids octave errors): the first local maximum above 0.8 of the global maximum.
  let gmax = 0;
  for (let lag = minLag; lag <= maxLag; lag++) gmax = Math.max(gmax, r[lag]);
  for (let lag = minLag + 1; lag <= maxLag; lag++) {
    if (r[lag] >= 0.85 * gmax && r[lag] >= r[lag - 1] && r[lag] >= r[lag + 1]) {
      best = r[lag];
      bestLag = lag;
      break;
    }
  }
  return best > 0.5 ? fs / bestLag : 0;
}

/** Remove a centred moving average (high-pass) of `win` frames. */
function highPass(x: Float64Array, win: number): Float64Array {
  const out = new Float64Array(x.length);
  for (let i = 0; i < x.length; i++) {
    let s = 0;
    let n = 0;
    for (let j = Math.max(0, i - win); j <= Math.min(x.length - 1, i + win); j++) {
      s += x[j];
      n++;
    }
    out[i] = x[i] - s / n;
  }
  return out;
}

/** Power spectrum (direct DFT) of x at the given frequencies. */
function power(x: Float64Array, fps: number, freqs: number[]): number[] {
  return freqs.map((f) => {
    let re = 0;
    let im = 0;
    for (let i = 0; i < x.length; i++) {
      const w = 0.5 - 0.5 * Math.cos((2 * Math.PI * i) / (x.length - 1));
      re += w * x[i] * Math.cos((2 * Math.PI * f * i) / fps);
      im += w * x[i] * Math.sin((2 * Math.PI * f * i) / fps);
    }
    return (re * re + im * im) / x.length;
  });
}

/** Normalised cross-correlation of a and b at lag (b shifted later by `lag` frames). */
function xcorr(a: Float64Array, b: Float64Array, lag: number): number {
  const ma = mean(a);
  const mb = mean(b);
  let s = 0;
  let ea = 0;
  let eb = 0;
  for (let i = 0; i < a.length; i++) {
    const j = i + lag;
    if (j < 0 || j >= b.length) continue;
    s += (a[i] - ma) * (b[j] - mb);
    ea += (a[i] - ma) ** 2;
    eb += (b[j] - mb) ** 2;
  }
  return s / Math.sqrt(ea * eb + 1e-30);
}

beforeAll(async () => {
  dirA = mkdtempSync(path.join(tmpdir(), 'lm-sim-a-'));
  dirB = mkdtempSync(path.join(tmpdir(), 'lm-sim-b-'));
  const params = defaultParams(7);
  await writeSimulatedCorpus(params, dirA, { totalEpisodes: N_EPISODES, workers: 1 });
  await writeSimulatedCorpus(defaultParams(7), dirB, { totalEpisodes: N_EPISODES, workers: 1 });
  const corpus = await readCorpus(dirA);
  episodes = corpus.episodes;
  meta = corpus.meta as Record<string, unknown>;
});

afterAll(() => {
  rmSync(dirA, { recursive: true, force: true });
  rmSync(dirB, { recursive: true, force: true });
});

describe('simulated corpus: determinism and layout', () => {
  it('the same seed writes byte-identical files', () => {
    const files = listFiles(dirA);
    expect(files).toEqual(listFiles(dirB));
    expect(files.filter((f) => f.endsWith('.wav'))).toHaveLength(N_EPISODES);
    for (const f of files) {
      expect(Buffer.compare(readFileSync(path.join(dirA, f)), readFileSync(path.join(dirB, f))), f).toBe(0);
    }
  });

  it('one episode regenerated alone equals the one in the corpus', () => {
    const again = generateEpisode(defaultParams(7), 's2', 3).episode;
    const written = readFileSync(path.join(dirA, 's2', 'ep004.wav'));
    expect(Buffer.compare(Buffer.from(encodeWav(again.audio, { bitDepth: 16 })), written)).toBe(0);
  });

  it('different seeds give different episodes', () => {
    const a = generateEpisode(defaultParams(1), 's1', 0).episode;
    const b = generateEpisode(defaultParams(2), 's1', 0).episode;
    expect(a.phones.map((p) => p.label).join()).not.toEqual(b.phones.map((p) => p.label).join());
    expect(a.motion.streams[3][50]).not.toEqual(b.motion.streams[3][50]);
  });

  it('writes 44.1 kHz audio, 125 fps motion of the same length and the 3 subjects', () => {
    expect(new Set(episodes.map((e) => e.subject))).toEqual(new Set(['s1', 's2', 's3']));
    for (const e of episodes) {
      expect(e.audio.sampleRate).toBe(44100);
      expect(e.motion.fps).toBe(125);
      const dur = e.audio.channels[0].length / 44100;
      expect(dur).toBeGreaterThanOrEqual(1);
      expect(dur).toBeLessThanOrEqual(37);
      expect(Math.abs(e.motion.streams[0].length / 125 - dur)).toBeLessThan(0.02);
      expect(e.phones[e.phones.length - 1].end).toBeCloseTo(dur, 3);
    }
  });

  it('the default corpus has 259 episodes: 205 for s1 + s2, 54 for s3, durations 1-37 s, skewed', () => {
    const params = defaultParams(1);
    const refs = corpusEpisodes(params);
    const count = (s: string) => refs.filter((r) => r.subject === s).length;
    expect(refs).toHaveLength(259);
    expect(count('s1') + count('s2')).toBe(205);
    expect(count('s3')).toBe(54);
    const d = refs.map((r) => planOf(params, r.subject, r.index).duration);
    expect(Math.min(...d)).toBeGreaterThanOrEqual(1);
    expect(Math.max(...d)).toBeLessThanOrEqual(37);
    expect(Math.max(...d)).toBeGreaterThan(20);
    expect(median(d)).toBeLessThan(mean(d));
    expect(median(d)).toBeLessThan(8);
  });
});

describe('simulated corpus: sound', () => {
  it('phone shares stay near the AVLC figures (laughter-facts.md)', () => {
    const params = defaultParams(1);
    const counts = new Map<string, number>();
    let n = 0;
    for (const r of corpusEpisodes(params)) {
      const subject = params.subjects.find((s) => s.id === r.subject)!;
      for (const p of transcribe(planOf(params, r.subject, r.index), subject.rhythm.highThreshold)) {
        counts.set(p.label, (counts.get(p.label) ?? 0) + 1);
        n++;
      }
    }
    const share = (l: string) => (counts.get(l) ?? 0) / n;
    // AVLC: fricative 31%, sil 30%, a 12%, ic 10%, e 8%, click 3%, plosive 2%, ne 2%, nasal 1%.
    expect(share('fricative')).toBeGreaterThan(0.25);
    expect(share('fricative')).toBeLessThan(0.38);
    expect(share('sil')).toBeGreaterThan(0.24);
    expect(share('sil')).toBeLessThan(0.37);
    expect(share('a')).toBeGreaterThan(0.06);
    expect(share('a')).toBeLessThan(0.18);
    expect(share('ic')).toBeGreaterThan(0.05);
    expect(share('ic')).toBeLessThan(0.15);
    expect(share('e')).toBeGreaterThan(0.04);
    expect(share('e')).toBeLessThan(0.13);
    for (const l of ['click', 'plosive', 'ne', 'nasal']) {
      expect(share(l), l).toBeGreaterThan(0.003);
      expect(share(l), l).toBeLessThan(0.06);
    }
    for (const l of ['o', 'grunt', 'cackle']) expect(share(l), l).toBeGreaterThan(0);
    for (const l of PHONES) expect(counts.has(l), l).toBe(true);
  });

  it('high-intensity phones are louder than low ones in the written audio, per phone class', () => {
    // Classes: each phone, plus the four laugh vowels pooled.
    const db: Record<string, { low: number[]; high: number[] }> = {};
    for (const e of episodes) {
      const x = e.audio.channels[0];
      for (const p of e.phones) {
        if (!p.intensity) continue;
        const v = segmentDb(x, 44100, p.start, p.end);
        (db[p.label] ??= { low: [], high: [] })[p.intensity].push(v);
        if (['a', 'e', 'ic', 'o'].includes(p.label))
          (db.vowels ??= { low: [], high: [] })[p.intensity].push(v);
      }
    }
    const checked: string[] = [];
    for (const [label, v] of Object.entries(db)) {
      if (v.low.length < 5 || v.high.length < 5) continue;
      expect(mean(v.high), label).toBeGreaterThan(mean(v.low) + 3);
      checked.push(label);
    }
    expect(checked).toContain('fricative');
    expect(checked).toContain('vowels');
  });

  it('the audio pitch of vowels follows the generated F0, and high vowels are higher-pitched', () => {
    const params = defaultParams(7);
    const rel: number[] = [];
    const byIntensity: Record<'low' | 'high', number[]> = { low: [], high: [] };
    for (const r of corpusEpisodes(params, { totalEpisodes: N_EPISODES })) {
      const sim = generateEpisode(params, r.subject, r.index);
      const x = sim.episode.audio.channels[0];
      const subjectF0 = params.subjects.find((s) => s.id === r.subject)!.voice.f0MedianHz;
      for (const p of sim.episode.phones) {
        if (!['a', 'e', 'ic', 'o'].includes(p.label) || p.end - p.start < 0.06) continue;
        const mid = (p.start + p.end) / 2;
        const f = autocorrPitch(x, 44100, mid - 0.02, mid + 0.02);
        const g = sim.f0[Math.round(mid * 125)];
        if (f > 0 && g > 0) rel.push(Math.abs(f - g) / g);
        if (f > 0 && p.intensity) byIntensity[p.intensity].push(f / subjectF0);
      }
    }
    expect(rel.length).toBeGreaterThan(40);
    expect(median(rel)).toBeLessThan(0.05);
    expect(median(byIntensity.high)).toBeGreaterThan(median(byIntensity.low) * 1.1);
  });

  it('syllables pulse at 3.6-5.6 Hz inside bouts (TextGrid vowel onsets and audio envelope)', () => {
    const rates: number[] = [];
    const freqs = Array.from({ length: 61 }, (_, i) => 2 + i * 0.1);
    const pooled = new Array(freqs.length).fill(0);
    for (const e of episodes) {
      // Bouts: vowel onsets not separated by an inhalation (sil > 0.15 s, ne, fricative > 0.25 s).
      let onsets: number[] = [];
      const flush = () => {
        if (onsets.length >= 3) {
          const iois = onsets
            .slice(1)
            .map((t, i) => t - onsets[i])
            .filter((d) => d < 0.35);
          if (iois.length >= 2) rates.push(1 / median(iois));
        }
        onsets = [];
      };
      for (const p of e.phones) {
        const d = p.end - p.start;
        if (['a', 'e', 'ic', 'o', 'grunt', 'cackle', 'nasal'].includes(p.label)) onsets.push(p.start);
        else if ((p.label === 'sil' && d > 0.15) || p.label === 'ne' || (p.label === 'fricative' && d > 0.25))
          flush();
      }
      flush();
      // Audio: the energy envelope's spectrum in 2-8 Hz, pooled over episodes.
      const env = highPass(rmsEnvelope(e.audio.channels[0], 44100, 125, e.motion.streams[0].length), 40);
      power(env, 125, freqs).forEach((p, i) => {
        pooled[i] += p;
      });
    }
    expect(rates.length).toBeGreaterThan(10);
    for (const r of rates) {
      expect(r).toBeGreaterThanOrEqual(3.6);
      expect(r).toBeLessThanOrEqual(5.6 + 1e-9);
    }
    const peak = freqs[pooled.indexOf(Math.max(...pooled))];
    expect(peak).toBeGreaterThanOrEqual(3.6);
    expect(peak).toBeLessThanOrEqual(5.6);
  });
});

describe('simulated corpus: motion', () => {
  it('all 6 angles are finite, within plausible bounds, and moving', () => {
    for (const e of episodes) {
      e.motion.streams.forEach((s, k) => {
        let lo = Number.POSITIVE_INFINITY;
        let hi = Number.NEGATIVE_INFINITY;
        let finite = true;
        for (const v of s) {
          finite &&= Number.isFinite(v);
          lo = Math.min(lo, v);
          hi = Math.max(hi, v);
        }
        expect(finite, STREAMS[k]).toBe(true);
        expect(Math.max(Math.abs(lo), Math.abs(hi)), STREAMS[k]).toBeLessThan(40);
        expect(hi - lo, `${e.subject}/${e.id} ${STREAMS[k]}`).toBeGreaterThan(0.3);
      });
    }
  });

  it('torso pitch moves in the published rhythm ranges (1.27-3.66 Hz body, ~5 Hz pulses)', () => {
    const freqs = Array.from({ length: 91 }, (_, i) => 0.5 + i * 0.1);
    const pooled = new Array(freqs.length).fill(0);
    for (const e of episodes) {
      // The shaking component: minus a 0.5 s moving average (slow lean and sway removed).
      const x = highPass(e.motion.streams[3], 31);
      power(x, 125, freqs).forEach((p, i) => {
        pooled[i] += p;
      });
    }
    const peak = freqs[pooled.indexOf(Math.max(...pooled))];
    expect(peak).toBeGreaterThanOrEqual(1.27);
    expect(peak).toBeLessThanOrEqual(5.6);
  });

  it('torso pitch velocity follows the audio energy envelope (same respiratory drive)', () => {
    const best: number[] = [];
    const nullBest: number[] = [];
    for (const e of episodes) {
      const tp = e.motion.streams[3];
      const vel = new Float64Array(tp.length);
      for (let i = 1; i < tp.length; i++) vel[i] = (tp[i] - tp[i - 1]) * 125;
      const env = rmsEnvelope(e.audio.channels[0], 44100, 125, tp.length);
      // Null: the same envelope circularly shifted by half the episode (rhythm kept, timing broken).
      const shifted = new Float64Array(env.length);
      for (let i = 0; i < env.length; i++) shifted[i] = env[(i + (env.length >> 1)) % env.length];
      let m = -1;
      let m0 = -1;
      for (let lag = 0; lag <= 20; lag++) {
        m = Math.max(m, xcorr(env, vel, lag));
        m0 = Math.max(m0, xcorr(shifted, vel, lag));
      }
      best.push(m);
      nullBest.push(m0);
    }
    expect(median(best)).toBeGreaterThan(0.15);
    expect(median(best) - median(nullBest)).toBeGreaterThan(0.1);
  });

  it('the head lags the torso (cross-correlation peak at a positive lag)', () => {
    const lags = Array.from({ length: 41 }, (_, i) => i - 20);
    const pooled = new Array(lags.length).fill(0);
    for (const e of episodes) {
      const torso = highPass(e.motion.streams[3], 62);
      const head = highPass(e.motion.streams[0], 62);
      lags.forEach((lag, i) => {
        pooled[i] += xcorr(torso, head, lag);
      });
    }
    const peakLag = lags[pooled.indexOf(Math.max(...pooled))];
    expect(peakLag).toBeGreaterThan(0);
    expect(Math.max(...pooled) / episodes.length).toBeGreaterThan(0.2);
  });
});

/** Seed of the style checks (any seed should do; the ranges leave room for a few episodes' spread). */
const STYLE_SEED = 7;

interface StyleSample {
  params: SimulatorParams;
  /** The first 4 episodes of each subject. */
  first: Record<string, { episode: Episode; stats: EpisodeMotionStats }[]>;
  /** The 2 loudest of each subject's first 40 episodes that last at most 10 s. */
  intense: Record<string, EpisodeMotionStats[]>;
}

function sampleStyle(id: string): StyleSample {
  const params = styleParams(id, STYLE_SEED);
  const first: StyleSample['first'] = {};
  const intense: StyleSample['intense'] = {};
  for (const s of params.subjects) {
    first[s.id] = [0, 1, 2, 3].map((i) => {
      const episode = generateEpisode(params, s.id, i).episode;
      return { episode, stats: episodeMotionStats(episode) };
    });
    const loud = Array.from({ length: 40 }, (_, i) => ({ i, plan: planOf(params, s.id, i) }))
      .filter((x) => x.plan.duration <= 10)
      .map((x) => ({ i: x.i, L: Math.max(...x.plan.bouts.map((b) => b.loudness)) }))
      .sort((a, b) => b.L - a.L)
      .slice(0, 2);
    intense[s.id] = loud.map((x) => episodeMotionStats(generateEpisode(params, s.id, x.i).episode));
  }
  return { params, first, intense };
}

const samples = new Map<string, StyleSample>();
const sampleOf = (id: string) => {
  if (!samples.has(id)) samples.set(id, sampleStyle(id));
  return samples.get(id)!;
};

describe('simulated corpus: motion styles, measured on generated episodes', () => {
  it('keeps the audio and the transcription of the default style byte-identical (recorded hashes)', async () => {
    // sha256 of the files written before the motion was recalibrated (seed 1): the voice, rhythm and
    // phones the bundled phone recognizer was trained on must not move when only the motion changes.
    const recorded: Record<string, [number, string, string]> = {
      s1: [
        0,
        '6c05854839786012eb37a993a668a1069c35562746b8aeb6b51887e37265457b',
        '8f611fb75fd36167b0e0e9bf935a978fac317725da8fc85a3077c037960a9013',
      ],
      s2: [
        1,
        '25801f49d7181eab2e38ea951de650163a83fdd537c64a4b8290aef8112ce4ad',
        'e313084c7011b38c2a42833c2f090206feed2b1fdc6158b06eafd174df7caaad',
      ],
      s3: [
        2,
        '69c1d248a099d91a09ee7947487e47883b7c2e991781ab7e84f85593a6fcca3c',
        '3db0fd5a39b376ef7ce73c3da497cd03e663e777352a189dedae97b2cc501eff',
      ],
    };
    const dir = mkdtempSync(path.join(tmpdir(), 'lm-sim-hash-'));
    const sha = (f: string) => createHash('sha256').update(readFileSync(f)).digest('hex');
    try {
      for (const [subject, [index, wav, textGrid]] of Object.entries(recorded)) {
        const w = await writeEpisode(dir, generateEpisode(styleParams('default', 1), subject, index).episode);
        expect(sha(w.wavPath), `${subject} wav`).toBe(wav);
        expect(sha(w.textGridPath), `${subject} TextGrid`).toBe(textGrid);
      }
    } finally {
      rmSync(dir, { recursive: true, force: true });
    }
  });

  it.each(STYLES.map((s) => s.id))(
    '%s: the pulse-locked torso shake (3-6 Hz rms in bouts) is in its documented range',
    (id) => {
      const { first } = sampleOf(id);
      const expected = STYLES.find((s) => s.id === id)!.expected.shakeRmsDeg;
      for (const [subject, eps] of Object.entries(first)) {
        const rms = poolMotion(eps.map((e) => e.stats)).torsoPitchBandRmsDeg;
        expect(rms, `${id} ${subject}`).toBeGreaterThanOrEqual(expected[subject][0]);
        expect(rms, `${id} ${subject}`).toBeLessThanOrEqual(expected[subject][1]);
      }
    },
  );

  it('default: s1 shakes most, s2 least, s3 (held out) between; s3 sways most at 1.3-3.7 Hz', () => {
    const m = Object.fromEntries(
      Object.entries(sampleOf('default').first).map(([k, v]) => [k, poolMotion(v.map((e) => e.stats))]),
    );
    expect(m.s1.torsoPitchBandRmsDeg).toBeGreaterThan(m.s3.torsoPitchBandRmsDeg);
    expect(m.s3.torsoPitchBandRmsDeg).toBeGreaterThan(m.s2.torsoPitchBandRmsDeg);
    // A strong shaker: about 3-5 deg peak to peak (rms x 2.83) during bouts.
    expect(m.s1.torsoPitchBandRmsDeg * 2 * Math.SQRT2).toBeGreaterThan(2.3);
    expect(m.s3.torsoPitchSlowRmsDeg).toBeGreaterThan(m.s1.torsoPitchSlowRmsDeg);
    expect(m.s1.torsoPitchSlowRmsDeg).toBeGreaterThan(m.s2.torsoPitchSlowRmsDeg);
  });

  it('alt: another ordering, s2 shakes most, s1 least, s3 between', () => {
    const m = Object.fromEntries(
      Object.entries(sampleOf('alt').first).map(([k, v]) => [k, poolMotion(v.map((e) => e.stats))]),
    );
    expect(m.s2.torsoPitchBandRmsDeg).toBeGreaterThan(m.s3.torsoPitchBandRmsDeg);
    expect(m.s3.torsoPitchBandRmsDeg).toBeGreaterThan(m.s1.torsoPitchBandRmsDeg);
  });

  it.each(STYLES.map((s) => s.id))(
    '%s: intense laughs lean the torso or tilt the head back by 10-20 deg',
    (id) => {
      const { first, intense } = sampleOf(id);
      for (const [subject, eps] of Object.entries(intense)) {
        const back = eps.map((s) => Math.max(s.leanBackDeg, s.headTiltBackDeg));
        expect(Math.max(...back), `${id} ${subject}`).toBeGreaterThanOrEqual(10);
        expect(Math.max(...back), `${id} ${subject}`).toBeLessThanOrEqual(20);
        // Ordinary laughs lean less.
        const ordinary = first[subject].map((e) => Math.max(e.stats.leanBackDeg, e.stats.headTiltBackDeg));
        expect(median(ordinary), `${id} ${subject}`).toBeLessThan(Math.max(...back));
      }
    },
  );

  it.each(STYLES.map((s) => s.id))(
    '%s: audio energy and torso-pitch velocity correlate (same drive), unlike a shifted null',
    (id) => {
      const { first } = sampleOf(id);
      const all = Object.values(first).flat();
      const real = poolMotion(all.map((e) => e.stats)).energyTorsoVelPeak;
      let nullSums: LagSums | null = null;
      for (const { episode } of all) {
        const en = energyDb(episode);
        const shifted = Float64Array.from(en, (_, i) => en[(i + (en.length >> 1)) % en.length]);
        const v = velocity(episode.motion.streams[3], episode.motion.fps);
        nullSums = addLagSums(nullSums, lagSums(shifted, v, Math.round(MAX_LAG_S * 125)));
      }
      const nul = peakCorrelation(nullSums!, 125);
      expect(Math.abs(real.r)).toBeGreaterThan(0.3);
      expect(Math.abs(nul.r)).toBeLessThan(0.5 * Math.abs(real.r));
    },
  );

  it.each(STYLES.map((s) => s.id))(
    "%s: head and torso are linked, not locked, with the style's sign",
    (id) => {
      const { first } = sampleOf(id);
      const sign = STYLES.find((s) => s.id === id)!.expected.headTorsoSign;
      const pooled = poolMotion(Object.values(first).flatMap((v) => v.map((e) => e.stats))).torsoHeadVelPeak;
      expect(Math.sign(pooled.r), id).toBe(sign);
      expect(Math.abs(pooled.r), id).toBeGreaterThan(0.25);
      expect(Math.abs(pooled.r), id).toBeLessThan(0.9);
      // The head follows the torso (or reacts to it) within 0.15 s.
      expect(pooled.lagS).toBeGreaterThanOrEqual(0);
      expect(pooled.lagS).toBeLessThanOrEqual(0.15);
      for (const [subject, v] of Object.entries(first)) {
        const r = poolMotion(v.map((e) => e.stats)).torsoHeadVelPeak.r;
        expect(Math.sign(r), `${id} ${subject}`).toBe(sign);
      }
    },
  );

  it('alt moves differently from default on the same episode', () => {
    const a = sampleOf('default').first.s3[0].episode.motion.streams;
    const b = sampleOf('alt').first.s3[0].episode.motion.streams;
    const n = Math.min(a[0].length, b[0].length);
    let d = 0;
    for (let i = 0; i < n; i++) d += (a[0][i] - b[0][i]) ** 2;
    expect(Math.sqrt(d / n)).toBeGreaterThan(0.5);
  });
});

describe('simulated corpus: corpus.json', () => {
  it('says it is simulated and stores the generator, seed and all parameters', () => {
    expect(meta.simulated).toBe(true);
    expect(String(meta.description)).toMatch(/simulated/i);
    expect(meta.seed).toBe(7);
    expect(meta.style).toBe('default');
    const params = meta.parameters as ReturnType<typeof defaultParams>;
    expect(params).toEqual(JSON.parse(JSON.stringify(defaultParams(7))));
    expect((meta.generator as { name: string }).name).toBeTruthy();
  });

  it('its summary matches what was written', () => {
    const summary = meta.summary as {
      episodes: number;
      frames: number;
      perSubject: Record<string, { episodes: number; frames: number }>;
      motion: Record<string, MotionSummary>;
      phoneCounts: Record<string, number | { low: number; high: number }>;
      totalDurationS: number;
    };
    expect(summary.episodes).toBe(episodes.length);
    expect(summary.frames).toBe(episodes.reduce((a, e) => a + e.motion.streams[0].length, 0));
    for (const s of ['s1', 's2', 's3']) {
      const mine = episodes.filter((e) => e.subject === s);
      expect(summary.perSubject[s].episodes).toBe(mine.length);
      expect(summary.perSubject[s].frames).toBe(mine.reduce((a, e) => a + e.motion.streams[0].length, 0));
    }
    const total = episodes.reduce((a, e) => a + e.audio.channels[0].length / 44100, 0);
    expect(summary.totalDurationS).toBeCloseTo(total, 2);
    expect(Object.keys(summary.motion).sort()).toEqual(['s1', 's2', 's3']);
    for (const m of Object.values(summary.motion)) expect(m.torsoPitchBandRmsDeg).toBeGreaterThan(0);
    for (const label of PHONES) {
      const segs = episodes.flatMap((e) => e.phones.filter((p) => p.label === label));
      const c = summary.phoneCounts[label];
      if (typeof c === 'number') expect(c, label).toBe(segs.length);
      else {
        expect(c.low, label).toBe(segs.filter((p) => p.intensity === 'low').length);
        expect(c.high, label).toBe(segs.filter((p) => p.intensity === 'high').length);
      }
    }
  });
});

describe('simulator parameters and CLI', () => {
  it('merges overrides by subject id and rejects bad values with the JSON path', () => {
    const merged = mergeParams(defaultParams(3), { subjects: [{ id: 's2', motion: { headLagS: 0.2 } }] });
    expect(merged.subjects.map((s) => s.motion.headLagS)).toEqual([0.03, 0.2, 0.06]);
    expect(() => validateParams(merged)).not.toThrow();
    const bad = mergeParams(defaultParams(3), { subjects: [{ id: 's1', rhythm: { pulseRateHz: 'fast' } }] });
    expect(() => validateParams(bad, 'p.json')).toThrow(
      /p\.json: \$\.subjects\[0\]\.rhythm\.pulseRateHz: expected a finite number/,
    );
    const typo = mergeParams(defaultParams(3), { motion: { sensorNoise: 1 } });
    expect(() => validateParams(typo)).toThrow(FormatError);
    const vowel = mergeParams(defaultParams(3), {
      subjects: [{ id: 's1', voice: { vowelWeights: { u: 1 } } }],
    });
    expect(() => validateParams(vowel)).toThrow(/vowelWeights\.u/);
  });

  it('npm run corpus writes a small corpus and prints a summary that says simulated', () => {
    const dir = mkdtempSync(path.join(tmpdir(), 'lm-sim-cli-'));
    try {
      const r = spawnSync(
        process.execPath,
        [
          '--import',
          'tsx',
          'src/cli/corpus.ts',
          '--out',
          dir,
          '--episodes',
          '3',
          '--workers',
          '1',
          '--seed',
          '4',
        ],
        { encoding: 'utf8' },
      );
      expect(r.status, r.stderr).toBe(0);
      expect(r.stdout).toMatch(/SIMULATED/);
      expect(r.stdout).toMatch(/3 episodes/);
      expect(listFiles(dir).filter((f) => f.endsWith('.motion.csv'))).toHaveLength(3);
      const bad = spawnSync(
        process.execPath,
        ['--import', 'tsx', 'src/cli/corpus.ts', '--episodes', 'many'],
        {
          encoding: 'utf8',
        },
      );
      expect(bad.status).toBe(2);
      expect(bad.stderr).toMatch(/--episodes must be an integer/);
    } finally {
      rmSync(dir, { recursive: true, force: true });
    }
  });

  it('npm run corpus --style alt writes the alt parameters, its id and different motion', async () => {
    const dir = mkdtempSync(path.join(tmpdir(), 'lm-sim-style-'));
    const run = (args: string[]) =>
      spawnSync(
        process.execPath,
        ['--import', 'tsx', 'src/cli/corpus.ts', '--out', dir, '--episodes', '3', '--workers', '1', ...args],
        { encoding: 'utf8' },
      );
    try {
      const r = run(['--seed', '4', '--style', 'alt']);
      expect(r.status, r.stderr).toBe(0);
      expect(r.stdout).toMatch(/style alt/);
      expect(r.stdout).toMatch(/simulated motion per subject/);
      const alt = await readCorpus(dir);
      const altMeta = alt.meta as { style: string; parameters: unknown };
      expect(altMeta.style).toBe('alt');
      expect(altMeta.parameters).toEqual(JSON.parse(JSON.stringify(styleParams('alt', 4))));
      const written = alt.episodes.find((e) => e.subject === 's1' && e.id === 'ep001')!.motion.streams;
      const def = generateEpisode(defaultParams(4), 's1', 0).episode.motion.streams;
      let d = 0;
      const n = Math.min(written[3].length, def[3].length);
      for (let i = 0; i < n; i++) d += (written[3][i] - def[3][i]) ** 2;
      expect(Math.sqrt(d / n)).toBeGreaterThan(0.5);
      const unknown = run(['--style', 'nope']);
      expect(unknown.status).toBe(2);
      expect(unknown.stderr).toMatch(/unknown --style "nope" \(known: default, alt, mid\)/);
    } finally {
      rmSync(dir, { recursive: true, force: true });
    }
  });
});

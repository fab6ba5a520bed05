/**
 * Trains the laugh planner (planner-model.ts) from transcribed laughs with their audio features:
 * 0. the silences before and after a laugh get log-normal durations of their own; the rest is the chain;
 * 1. each phone label's log durations get a Gaussian mixture sized by BIC (duration-mixture.ts); a
 *    (label, duration class) pair is a state of the semi-Markov chain; the silence classes above the
 *    shortest are pauses, and the crossing of the two shortest silence classes is the pause threshold;
 * 2. pauses cut episodes into bouts (bouts.ts); a bout's level is its mean non-silent energy ranked
 *    within its speaker (so gain and voice differences between speakers do not decide the level), and
 *    every phone takes its bout's level (a pause: the bout it leads into); ranks are binned into levels;
 * 3. counts per level give the start and transition probabilities (transitions also per bucket of the
 *    phone count into the bout, shrunk to the level's, then to the pooled row), means per level the log-duration,
 *    high-label, pitch (semitones from the speaker's median F0) and energy (dB from the speaker's median
 *    non-silent energy) of each state; every per-level estimate is shrunk towards the state's pooled one
 *    with a fixed pseudo-count (a Dirichlet / normal prior centred on the pooled estimate), so rare
 *    states stay usable at every level;
 * 4. residuals of the phone means give the bout and phone random effects and the declination.
 */
import type { Phone } from '../core/phonemes.ts';
import type { AudioFeatures, PhoneSegment } from '../core/types.ts';
import { mergeRuns } from './bouts.ts';
import { assignComponent, type MixtureComponent, selectMixture } from './duration-mixture.ts';
import {
  type ContourEffects,
  PLANNER_FORMAT,
  PLANNER_VERSION,
  type PlannerModel,
  type PlannerState,
  SHAPE_POINTS,
} from './planner-model.ts';
import { median } from '../core/median.ts';

export interface PlannerTrainingEpisode {
  subject: string;
  phones: readonly PhoneSegment[];
  features: AudioFeatures;
}

export interface TrainPlannerOptions {
  /** Intensity levels (default 3). */
  levels?: number;
  /** Pseudo-count of the pooled prior for per-level estimates (default 20). */
  priorCount?: number;
  /** Largest number of duration classes per label (default 3). */
  maxDurationClasses?: number;
  /** Bucket edges of the phone count into a bout that transitions depend on (default 1,2,3,4,6,9,13). */
  boutPositionEdges?: number[];
  /** Smallest number of phones in a duration class (default 30). */
  minClassCount?: number;
  /** Described in the model's training block. */
  source?: string;
  /**
   * Real transcribed laughs (phones only: no audio features, so no intensity level) pooled into the
   * phone chain: their starts and transitions join every level's counts, weighted so that they make up
   * `share` of each level's counts (0 = the corpus alone).
   */
  real?: { sequences: readonly (readonly PhoneSegment[])[]; share: number; source: string };
}

interface Phon {
  seg: PhoneSegment;
  state: number;
  level: number;
  bout: number;
  subject: string;
  /** Mean pitch (st) of its voiced frames, NaN if none; mean energy (dB) rel. to the speaker. */
  pitch: number;
  energy: number;
  pitchShape: number[];
  energyShape: number[];
  frames: number;
  voiced: number;
  /** The silence before or after the laugh (modelled apart from the chain). */
  edge: boolean;
}

const mean = (v: readonly number[]) => (v.length ? v.reduce((a, b) => a + b, 0) / v.length : Number.NaN);
const variance = (v: readonly number[]) => {
  const m = mean(v);
  return v.length > 1 ? v.reduce((a, b) => a + (b - m) ** 2, 0) / (v.length - 1) : Number.NaN;
};
function quantile(v: readonly number[], q: number): number {
  const s = [...v].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.max(0, Math.floor(q * (s.length - 1))))];
}

/** Log-normal fit of log durations (a quarter second, wide, when there are none). */
const logNormalOf = (logs: readonly number[]) => ({
  logMean: logs.length ? mean(logs) : Math.log(0.25),
  logSd: logs.length > 1 ? Math.max(0.05, Math.sqrt(variance(logs))) : 0.5,
});

/** Shrunk mean: (sum + prior * pooled) / (n + prior); the pooled value when there is no data. */
const shrink = (sum: number, n: number, pooled: number, prior: number) =>
  Number.isFinite(pooled) ? (sum + prior * pooled) / (n + prior) : n > 0 ? sum / n : 0;

/** The log-duration where the class decision leaves class 0 (the gap/pause boundary). */
function classBoundary(comps: readonly MixtureComponent[]): number {
  if (comps.length < 2) return comps[0].mean;
  for (let x = comps[0].mean; x <= comps[1].mean; x += 0.001) if (assignComponent(x, comps) !== 0) return x;
  return 0.5 * (comps[0].mean + comps[1].mean);
}

function frameRange(seg: PhoneSegment, fps: number, n: number): [number, number] {
  return [Math.max(0, Math.round(seg.start * fps)), Math.min(n, Math.round(seg.end * fps))];
}

export function trainPlanner(
  episodes: readonly PlannerTrainingEpisode[],
  options: TrainPlannerOptions = {},
): PlannerModel {
  if (episodes.length === 0) throw new RangeError('trainPlanner: no training episodes');
  const K = options.levels ?? 3;
  const prior = options.priorCount ?? 20;
  const fps = episodes[0].features.fps;
  const runs = episodes.map((e) => mergeRuns(e.phones));

  // 1. Duration classes per label.
  const byLabel = new Map<Phone, number[]>();
  const isEdge = (r: readonly PhoneSegment[], i: number) =>
    r[i].label === 'sil' && (i === 0 || i === r.length - 1);
  for (const r of runs)
    for (const [i, p] of r.entries()) {
      if (isEdge(r, i)) continue;
      if (!byLabel.has(p.label)) byLabel.set(p.label, []);
      byLabel.get(p.label)?.push(Math.log(p.end - p.start));
    }
  const mixtures = new Map<Phone, MixtureComponent[]>();
  const stateIndex = new Map<string, number>();
  const stateDefs: { label: Phone; cls: number }[] = [];
  for (const [label, x] of [...byLabel.entries()].sort((a, b) => (a[0] < b[0] ? -1 : 1))) {
    const comps = selectMixture(x, options.maxDurationClasses ?? 3, options.minClassCount ?? 30);
    mixtures.set(label, comps);
    comps.forEach((_, c) => {
      stateIndex.set(`${label}/${c}`, stateDefs.length);
      stateDefs.push({ label, cls: c });
    });
  }
  const silComps = mixtures.get('sil');
  if (!silComps) throw new RangeError('trainPlanner: the training transcriptions hold no silence');
  const pauseThresholdS = Math.exp(classBoundary(silComps));
  const isPause = (label: Phone, cls: number) => label === 'sil' && (silComps.length === 1 || cls > 0);
  const S = stateDefs.length;
  const stateOf = (p: PhoneSegment) => {
    const comps = mixtures.get(p.label) as MixtureComponent[];
    return stateIndex.get(`${p.label}/${assignComponent(Math.log(p.end - p.start), comps)}`) as number;
  };

  // Speaker references: median voiced F0, median non-silent energy.
  const subjects = [...new Set(episodes.map((e) => e.subject))].sort();
  const refHz = new Map<string, number>();
  const refDb = new Map<string, number>();
  for (const s of subjects) {
    const f0: number[] = [];
    const db: number[] = [];
    episodes.forEach((e, i) => {
      if (e.subject !== s) return;
      const n = e.features.pitchHz.length;
      for (const p of runs[i]) {
        const [a, b] = frameRange(p, fps, n);
        for (let k = a; k < b; k++) {
          if (e.features.pitchHz[k] > 0) f0.push(e.features.pitchHz[k]);
          if (p.label !== 'sil') db.push(e.features.energyDb[k]);
        }
      }
    });
    refHz.set(s, f0.length ? median(f0) : 200);
    refDb.set(s, db.length ? median(db) : 60);
  }

  // 2. Phones with their state, bout, per-phone contour summaries; bout levels.
  const phons: Phon[][] = [];
  let boutId = 0;
  const boutSubject: string[] = [];
  const boutEnergy: number[] = [];
  episodes.forEach((e, ei) => {
    const n = e.features.pitchHz.length;
    const rH = refHz.get(e.subject) as number;
    const rD = refDb.get(e.subject) as number;
    const list: Phon[] = [];
    let bout = -1;
    let inBout = false;
    for (const [si, seg] of runs[ei].entries()) {
      const state = stateOf(seg);
      const pause = isPause(seg.label, stateDefs[state].cls);
      if (pause) inBout = false;
      else if (!inBout && seg.label !== 'sil') {
        inBout = true;
        bout = boutId++;
        boutSubject.push(e.subject);
        boutEnergy.push(0);
      }
      const [a, b] = frameRange(seg, fps, n);
      const st: number[] = [];
      const db: number[] = [];
      for (let k = a; k < b; k++) {
        const f = e.features.pitchHz[k];
        if (f > 0) st.push(12 * Math.log2(f / rH));
        db.push(e.features.energyDb[k] - rD);
      }
      const pitch = mean(st);
      const energy = mean(db);
      const pitchShape: number[] = [];
      const energyShape: number[] = [];
      if (b - a >= 1)
        for (let j = 0; j < SHAPE_POINTS; j++) {
          const k = a + Math.min(b - a - 1, Math.floor(((j + 0.5) / SHAPE_POINTS) * (b - a)));
          const f = e.features.pitchHz[k];
          pitchShape.push(f > 0 && Number.isFinite(pitch) ? 12 * Math.log2(f / rH) - pitch : Number.NaN);
          energyShape.push(e.features.energyDb[k] - rD - energy);
        }
      list.push({
        seg,
        state,
        level: 0,
        bout: inBout || (!pause && bout >= 0) ? bout : -1,
        subject: e.subject,
        pitch,
        energy,
        pitchShape,
        energyShape,
        frames: b - a,
        voiced: st.length,
        edge: isEdge(runs[ei], si),
      });
    }
    phons.push(list);
  });
  // Bout loudness: mean energy of its non-silent frames.
  const sums = new Float64Array(boutId);
  const counts = new Float64Array(boutId);
  for (const list of phons)
    for (const p of list)
      if (p.bout >= 0 && p.seg.label !== 'sil' && Number.isFinite(p.energy)) {
        sums[p.bout] += p.energy * p.frames;
        counts[p.bout] += p.frames;
      }
  for (let b = 0; b < boutId; b++)
    boutEnergy[b] = counts[b] > 0 ? sums[b] / counts[b] : Number.NEGATIVE_INFINITY;
  const level = new Int32Array(boutId);
  for (const s of subjects) {
    const ids = [...Array(boutId).keys()]
      .filter((b) => boutSubject[b] === s)
      .sort((x, y) => boutEnergy[x] - boutEnergy[y]);
    ids.forEach((b, r) => {
      level[b] = Math.min(K - 1, Math.floor(((r + 0.5) / ids.length) * K));
    });
  }
  for (const list of phons) {
    // A phone outside bouts takes the level of the next bout, after the last bout that of the previous.
    let next = -1;
    for (let i = list.length - 1; i >= 0; i--) {
      if (list[i].bout >= 0) next = list[i].bout;
      list[i].level = next >= 0 ? level[next] : -1;
    }
    let prev = -1;
    for (const p of list) {
      if (p.bout >= 0) prev = p.bout;
      if (p.level < 0) p.level = prev >= 0 ? level[prev] : Math.floor(K / 2);
    }
  }

  // 3. Chain counts.
  const startC = Array.from({ length: K }, () => new Float64Array(S));
  // Transitions also depend on how far into its bout the chain is (its phone count, bucketed), so bout
  // lengths are not bound to the geometric law of a first-order chain.
  const edges = options.boutPositionEdges ?? [1, 2, 3, 4, 6, 9, 13];
  const B = edges.length + 1;
  const bucketOf = (pos: number) => edges.filter((e) => pos >= e).length;
  const transC = Array.from({ length: K }, () =>
    Array.from({ length: B }, () => Array.from({ length: S }, () => new Float64Array(S))),
  );
  /** Starts and bucketed transitions of sequences without levels; runs of a label the corpus lacks break the chain. */
  function realCounts(sequences: readonly (readonly PhoneSegment[])[]) {
    const start = new Float64Array(S);
    const trans = Array.from({ length: B }, () => Array.from({ length: S }, () => new Float64Array(S)));
    let n = 0;
    for (const seq of sequences) {
      const r = mergeRuns(seq);
      const core = r.filter((_, i) => !isEdge(r, i)).map((p) => (mixtures.has(p.label) ? stateOf(p) : -1));
      if (core.length && core[0] >= 0) start[core[0]]++;
      walkChain(core, (b, i) => {
        trans[b][core[i]][core[i + 1]]++;
        n++;
      });
    }
    return { start, trans, transitions: n, laughs: sequences.length };
  }
  /**
   * The transitions of one sequence of states (-1: a state the chain lacks, which breaks it), each with
   * its bout-position bucket: count(bucket, i) for the move from element i to i + 1.
   */
  function walkChain(states: readonly number[], count: (bucket: number, i: number) => void): void {
    let pos = 0;
    for (let i = 0; i < states.length; i++) {
      const s = states[i];
      const pause = s >= 0 && isPause(stateDefs[s].label, stateDefs[s].cls);
      if (i + 1 < states.length && s >= 0 && states[i + 1] >= 0) count(pause ? 0 : bucketOf(pos), i);
      pos = pause || s < 0 ? 0 : pos + 1;
    }
  }
  const initialSil: number[] = [];
  const finalSil: number[] = [];
  for (const list of phons) {
    const core = list.filter((p) => !p.edge);
    if (list.length && list[0].edge) initialSil.push(Math.log(list[0].seg.end - list[0].seg.start));
    const last = list[list.length - 1];
    if (list.length > 1 && last.edge) finalSil.push(Math.log(last.seg.end - last.seg.start));
    if (!core.length) continue;
    startC[core[0].level][core[0].state]++;
    walkChain(
      core.map((p) => p.state),
      (b, i) => transC[core[i].level][b][core[i].state][core[i + 1].state]++,
    );
  }
  const realChain = options.real && options.real.share > 0 ? realCounts(options.real.sequences) : null;
  if (realChain && options.real) {
    // Each level's counts become (1 - share) corpus and share real: the real counts, scaled to the
    // level's own totals, times share / (1 - share).
    const odds = options.real.share / (1 - options.real.share);
    const total = (rows: readonly Float64Array[]) =>
      rows.reduce((a, r) => a + r.reduce((x, y) => x + y, 0), 0);
    const realStarts = total([realChain.start]);
    const realTransitions = total(realChain.trans.flat());
    for (let k = 0; k < K; k++) {
      const ws = realStarts > 0 ? (odds * total([startC[k]])) / realStarts : 0;
      for (let j = 0; j < S; j++) startC[k][j] += ws * realChain.start[j];
      const wt = realTransitions > 0 ? (odds * total(transC[k].flat())) / realTransitions : 0;
      for (let b = 0; b < B; b++)
        for (let i = 0; i < S; i++)
          for (let j = 0; j < S; j++) transC[k][b][i][j] += wt * realChain.trans[b][i][j];
    }
  }
  const pooledRow = (rows: Float64Array[]) => {
    const p = new Float64Array(S);
    for (const r of rows) for (let j = 0; j < S; j++) p[j] += r[j];
    const sum = p.reduce((a, b) => a + b, 0);
    return sum > 0 ? Array.from(p, (x) => x / sum) : Array.from(p);
  };
  const smoothRow = (row: Float64Array, pooled: number[]) => {
    const n = row.reduce((a, b) => a + b, 0);
    if (pooled.every((x) => x === 0)) return Array.from(row, () => 0);
    return Array.from(row, (c, j) => (c + prior * pooled[j]) / (n + prior));
  };
  const startPooled = pooledRow(startC);
  const start = startC.map((r) => smoothRow(r, startPooled));
  const transPooled = [...Array(S).keys()].map((i) => pooledRow(transC.flatMap((m) => m.map((r) => r[i]))));
  const transitions = transC.map((byPos) => {
    const levelRows = [...Array(S).keys()].map((i) => {
      const sum = new Float64Array(S);
      for (const m of byPos) for (let j = 0; j < S; j++) sum[j] += m[i][j];
      return smoothRow(sum, transPooled[i]);
    });
    return byPos.map((m) => m.map((row, i) => smoothRow(row, levelRows[i])));
  });

  // Per-state, per-level estimates.
  const all = phons.flat().filter((p) => !p.edge);
  const byState = [...Array(S).keys()].map((s) => all.filter((p) => p.state === s));
  const pitchMeans: number[][] = [];
  const energyMeans: number[][] = [];
  const states: PlannerState[] = stateDefs.map(({ label, cls }, s) => {
    const ps = byState[s];
    const logD = ps.map((p) => Math.log(p.seg.end - p.seg.start));
    const poolMean = mean(logD);
    const poolVar = Number.isFinite(variance(logD)) ? variance(logD) : 0.01;
    const atLevel = (k: number) => ps.filter((p) => p.level === k);
    const logDurMean: number[] = [];
    const logDurSd: number[] = [];
    const pHigh: number[] = [];
    const pitchSt: number[] = [];
    const energyDb: number[] = [];
    const highPool = label === 'sil' ? 0 : mean(ps.map((p) => (p.seg.intensity === 'high' ? 1 : 0)));
    const pitchPool = mean(ps.filter((p) => Number.isFinite(p.pitch)).map((p) => p.pitch));
    const energyPool = mean(ps.filter((p) => Number.isFinite(p.energy)).map((p) => p.energy));
    for (let k = 0; k < K; k++) {
      const q = atLevel(k);
      const ld = q.map((p) => Math.log(p.seg.end - p.seg.start));
      const m = shrink(
        ld.reduce((a, b) => a + b, 0),
        ld.length,
        poolMean,
        prior,
      );
      logDurMean.push(m);
      const ss = ld.reduce((a, b) => a + (b - m) ** 2, 0);
      logDurSd.push(Math.max(0.02, Math.sqrt((ss + prior * poolVar) / (ld.length + prior))));
      pHigh.push(
        label === 'sil'
          ? 0
          : shrink(q.filter((p) => p.seg.intensity === 'high').length, q.length, highPool, prior),
      );
      // The mean of the finite values, shrunk towards the pooled one (0 when that is not finite either).
      const shrunkMean = (values: number[], pool: number): number => {
        const v = values.filter(Number.isFinite);
        return shrink(
          v.reduce((a, b) => a + b, 0),
          v.length,
          Number.isFinite(pool) ? pool : 0,
          prior,
        );
      };
      pitchSt.push(
        shrunkMean(
          q.map((p) => p.pitch),
          pitchPool,
        ),
      );
      energyDb.push(
        shrunkMean(
          q.map((p) => p.energy),
          energyPool,
        ),
      );
    }
    pitchMeans.push(pitchSt);
    energyMeans.push(energyDb);
    const shapeMean = (get: (p: Phon) => number[]) =>
      [...Array(SHAPE_POINTS).keys()].map((j) => {
        const v = ps.map((p) => get(p)[j]).filter((x) => x !== undefined && Number.isFinite(x));
        return v.length ? mean(v) : 0;
      });
    const frames = ps.reduce((a, p) => a + p.frames, 0);
    return {
      label,
      durationClass: cls,
      pause: isPause(label, cls),
      logDurMean,
      logDurSd,
      pHigh,
      voicedShare: frames > 0 ? ps.reduce((a, p) => a + p.voiced, 0) / frames : 0,
      pitchSt,
      pitchShape: shapeMean((p) => p.pitchShape),
      energyDb,
      energyShape: shapeMean((p) => p.energyShape),
    };
  });

  // 4. Random effects of the phone means around their state-level means.
  const effects = (
    value: (p: Phon) => number,
    means: number[][],
    inScope: (p: Phon) => boolean,
  ): ContourEffects => {
    const groups = new Map<number, number[]>();
    for (const p of all) {
      const v = value(p);
      if (p.bout < 0 || !inScope(p) || !Number.isFinite(v)) continue;
      if (!groups.has(p.bout)) groups.set(p.bout, []);
      groups.get(p.bout)?.push(v - means[p.state][p.level]);
    }
    const boutMeans: number[] = [];
    const within: number[] = [];
    let sxy = 0;
    let sxx = 0;
    for (const r of groups.values()) {
      const m = mean(r);
      boutMeans.push(m);
      if (r.length < 2) continue;
      r.forEach((x, i) => {
        const pos = i / (r.length - 1) - 0.5;
        sxy += pos * (x - m);
        sxx += pos * pos;
      });
    }
    const slope = sxx > 0 ? sxy / sxx : 0;
    for (const r of groups.values()) {
      if (r.length < 2) continue;
      const m = mean(r);
      r.forEach((x, i) => {
        within.push(x - m - slope * (i / (r.length - 1) - 0.5));
      });
    }
    return {
      boutSd: Math.sqrt(Math.max(0, variance(boutMeans) || 0)),
      phoneSd: Math.sqrt(Math.max(0, variance(within) || 0)),
      declination: slope,
    };
  };
  const voicedState = (p: Phon) => states[p.state].voicedShare >= 0.5;
  const pitch = effects((p) => p.pitch, pitchMeans, voicedState);
  const energy = effects(
    (p) => p.energy,
    energyMeans,
    (p) => p.seg.label !== 'sil',
  );
  const silDb = all.filter((p) => p.seg.label === 'sil' && Number.isFinite(p.energy)).map((p) => p.energy);
  const subjectRefs = subjects.map((s) => refHz.get(s) as number);
  return {
    format: PLANNER_FORMAT,
    version: PLANNER_VERSION,
    fps,
    levels: K,
    pauseThresholdS,
    states,
    start,
    boutPositionEdges: edges,
    transitions,
    initialSilence: logNormalOf(initialSil),
    finalSilence: logNormalOf(finalSil),
    pitch: {
      ...pitch,
      refHz: 2 ** mean(subjectRefs.map((x) => Math.log2(x))),
      unit: 'semitones',
    },
    energy: {
      ...energy,
      refDb: mean(subjects.map((s) => refDb.get(s) as number)),
      silenceFloorDb: silDb.length ? quantile(silDb, 0.02) : -40,
      unit: 'dB',
    },
    training: {
      source: options.source ?? 'corpus',
      subjects,
      episodes: episodes.length,
      phones: all.length,
      ...(realChain && options.real
        ? {
            real: {
              source: options.real.source,
              laughs: realChain.laughs,
              transitions: realChain.transitions,
              share: options.real.share,
            },
          }
        : {}),
    },
  };
}

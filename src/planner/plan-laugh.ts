/**
 * planLaugh: a laugh of a given duration and intensity, drawn from a trained planner model
 * (planner-model.ts): the pseudo-phoneme sequence with durations and low/high labels, and pitch and
 * energy at the model's fps on the motion grid t_k = k / fps, in the form extractFeatures() gives
 * (pitchHz 0 when unvoiced, energyDb in Praat's dB), so synthesize() and renderLaughAudio() take them.
 *
 * Sampling: the semi-Markov chain walks from a start state (its transitions also depend on how many
 * phones into its bout it is), each phone's duration drawn from its state's log-normal; the parameters at intensity u are interpolated linearly between the two nearest
 * levels (level k sits at u = (k + 0.5) / levels). The silences before and after the laugh are drawn
 * first (their own trained log-normals, at most a quarter of the laugh each); the chain runs until the
 * rest is filled and is cut where its last bout ends (of up to CHAIN_WALKS walks, the one whose last
 * bout ends nearest the final silence; failing that at the last boundary that splits no syllable),
 * and the remainder becomes silence. Contours: each phone's mean is its
 * state's level mean plus a bout offset, the bout's declination and a phone offset (all trained), with
 * the state's within-phone shape; the middle `voicedShare` of a voiced state's frames carry pitch.
 * Deterministic for a seed (src/core/prng.ts forks per task).
 */
import { FormatError } from '../core/errors.ts';
import { exp, log, pow } from '../core/portable-math.ts';
import { Rng } from '../core/prng.ts';
import type { AudioFeatures, PhoneSegment } from '../core/types.ts';
import { MAX_DURATION_S } from '../formats/limits.ts';
import { type IntensityInput, intensityAt, validateIntensity } from './intensity-curve.ts';
import { type PlannerModel, type PlannerState, SHAPE_POINTS } from './planner-model.ts';

export interface PlanOptions {
  /** Seconds. */
  duration: number;
  /** In [0, 1], or a curve over the laugh's time (intensity-curve.ts). */
  intensity: IntensityInput;
  /** Default 1. */
  seed?: number;
  /** Median F0 of the voice (Hz); default the training speakers' (model.pitch.refHz). */
  pitchHz?: number;
  /** Named in error messages. */
  name?: string;
}

export interface PlannedPhone extends PhoneSegment {
  /** Index into model.states. */
  state: number;
  /** Bout index, -1 for a pause or the silence around the laugh. */
  bout: number;
}

export interface LaughPlan {
  duration: number;
  phones: PlannedPhone[];
  features: AudioFeatures;
  /** The intensity used at each frame. */
  intensity: Float64Array;
  seed: number;
}

export const MIN_PLAN_DURATION_S = 0.3;
/** Shortest phone the chain draws: one frame at 125 fps. */
const MIN_PHONE_S = 0.008;
const LOWEST_F0 = 80;
/** Walks of the chain tried for a bout end near the end of the laugh. */
const CHAIN_WALKS = 8;
const HIGHEST_F0 = 950;

interface LevelMix {
  k0: number;
  k1: number;
  w: number;
}

function levelMix(model: PlannerModel, u: number): LevelMix {
  const p = Math.min(model.levels - 1, Math.max(0, u * model.levels - 0.5));
  const k0 = Math.floor(p);
  const k1 = Math.min(model.levels - 1, k0 + 1);
  return { k0, k1, w: p - k0 };
}

const lerp = (v: readonly number[], m: LevelMix) => v[m.k0] + m.w * (v[m.k1] - v[m.k0]);

const NUCLEI = new Set(['a', 'e', 'ic', 'o', 'grunt', 'cackle', 'nasal']);

export function planLaugh(model: PlannerModel, options: PlanOptions): LaughPlan {
  const name = options.name ?? 'planLaugh options';
  const D = options.duration;
  if (typeof D !== 'number' || !Number.isFinite(D) || D < MIN_PLAN_DURATION_S || D > MAX_DURATION_S)
    throw new FormatError(
      name,
      'duration',
      `seconds from ${MIN_PLAN_DURATION_S} to ${MAX_DURATION_S}`,
      String(D),
    );
  const intensity = validateIntensity(options.intensity, name, 'intensity');
  const pitchRef = options.pitchHz ?? model.pitch.refHz;
  if (!(pitchRef >= LOWEST_F0 && pitchRef <= HIGHEST_F0))
    throw new FormatError(
      name,
      'pitchHz',
      `a median F0 from ${LOWEST_F0} to ${HIGHEST_F0} Hz`,
      String(pitchRef),
    );
  const seed = options.seed ?? 1;
  const rng = new Rng(seed);
  const S = model.states.length;
  const mixAt = (t: number) => levelMix(model, intensityAt(intensity, t));

  // The chain.
  const chainRng = rng.fork('chain');
  const edgeSilence = (d: { logMean: number; logSd: number }) =>
    Math.min(0.25 * D, Math.max(2 * MIN_PHONE_S, exp(chainRng.normal(d.logMean, d.logSd))));
  const initialSil = edgeSilence(model.initialSilence);
  const finalSil = edgeSilence(model.finalSilence);
  const body = D - finalSil;
  const pauseState = model.states.findIndex((s) => s.pause);
  const row = new Float64Array(S);
  const edges = model.boutPositionEdges;
  const bucketOf = (p: number) => {
    let b = 0;
    while (b < edges.length && p >= edges[b]) b++;
    return b;
  };
  type Raw = { state: number; start: number; end: number };
  /** One walk of the chain from the onset silence until the body is filled. */
  const walk = (walkRng: Rng): Raw[] => {
    const draw = (probs: (k: number) => readonly number[], m: LevelMix): number => {
      const a = probs(m.k0);
      const b = probs(m.k1);
      for (let j = 0; j < S; j++) row[j] = a[j] + m.w * (b[j] - a[j]);
      if (row.every((x) => x <= 0)) return pauseState;
      return walkRng.categorical(row);
    };
    const raw: Raw[] = [{ state: pauseState, start: 0, end: initialSil }];
    let t = initialSil;
    let state = draw((k) => model.start[k], mixAt(t));
    // Phones of the current bout before the current phone (a pause resets it).
    let pos = 0;
    while (t < body) {
      const m = mixAt(t);
      const st = model.states[state];
      const d = Math.max(MIN_PHONE_S, exp(walkRng.normal(lerp(st.logDurMean, m), lerp(st.logDurSd, m))));
      raw.push({ state, start: t, end: t + d });
      t += d;
      const from = state;
      const bucket = st.pause ? 0 : bucketOf(pos);
      state = draw((k) => model.transitions[k][bucket][from], mixAt(t));
      pos = st.pause ? 0 : pos + 1;
    }
    return raw;
  };
  // The cut: preferably where a bout ends (the next phone is a pause) before the final silence, so the
  // last bout is not truncated; among a few walks the one whose last bout ends nearest the body's end.
  // Without any bout end, the last boundary that splits no syllable (not between an h and its vowel).
  let raw: Raw[] = [];
  let cut = -1;
  let bestGap = Number.POSITIVE_INFINITY;
  for (let w = 0; w < CHAIN_WALKS && bestGap > 0; w++) {
    const r = walk(chainRng.fork(w));
    for (let i = r.length - 2; i >= 1; i--) {
      if (r[i].end > body || model.states[r[i].state].pause || !model.states[r[i + 1].state].pause) continue;
      if (body - r[i].end < bestGap) {
        bestGap = body - r[i].end;
        raw = r;
        cut = i;
      }
      break;
    }
    if (w === 0 && cut < 0) raw = r;
  }
  if (cut < 0) {
    const label = (i: number) => model.states[raw[i].state].label;
    for (let i = raw.length - 1; i >= 0 && cut < 0; i--)
      if (raw[i].end <= body && !(i + 1 < raw.length && NUCLEI.has(label(i + 1)) && !NUCLEI.has(label(i))))
        cut = i;
  }
  const kept = raw.slice(0, cut + 1);
  const last = kept[kept.length - 1];
  const silStates = model.states.map((s, i) => ({ s, i })).filter(({ s }) => s.label === 'sil');
  if (last && model.states[last.state].label === 'sil') last.end = D;
  else {
    const start = last ? last.end : 0;
    // The silence class whose typical duration is nearest the remainder.
    const m = mixAt(start);
    const target = log(D - start);
    let best = silStates[0].i;
    let bestDist = Number.POSITIVE_INFINITY;
    for (const { s, i } of silStates) {
      const dist = Math.abs(lerp(s.logDurMean, m) - target);
      if (dist < bestDist) {
        bestDist = dist;
        best = i;
      }
    }
    kept.push({ state: best, start, end: D });
  }

  // Labels, intensity, bouts.
  const labelRng = rng.fork('labels');
  const phones: PlannedPhone[] = [];
  let bout = -1;
  let inBout = false;
  for (const r of kept) {
    const st = model.states[r.state];
    if (st.pause) inBout = false;
    else if (!inBout && st.label !== 'sil') {
      inBout = true;
      bout++;
    }
    const m = mixAt(r.start);
    phones.push({
      label: st.label,
      intensity: st.label === 'sil' ? null : labelRng.next() < lerp(st.pHigh, m) ? 'high' : 'low',
      start: r.start,
      end: r.end,
      state: r.state,
      bout: inBout ? bout : -1,
    });
  }

  const features = contours(model, phones, D, mixAt, pitchRef, rng.fork('contours'));
  const n = features.pitchHz.length;
  const intensityFrames = new Float64Array(n);
  for (let k = 0; k < n; k++) intensityFrames[k] = intensityAt(intensity, k / model.fps);
  return { duration: D, phones, features, intensity: intensityFrames, seed };
}

/** Value of a 5-point shape at relative position x in [0, 1] (linear, held at the ends). */
function shapeAt(shape: readonly number[], x: number): number {
  const p = x * SHAPE_POINTS - 0.5;
  if (p <= 0) return shape[0];
  if (p >= SHAPE_POINTS - 1) return shape[SHAPE_POINTS - 1];
  const i = Math.floor(p);
  return shape[i] + (p - i) * (shape[i + 1] - shape[i]);
}

function contours(
  model: PlannerModel,
  phones: readonly PlannedPhone[],
  duration: number,
  mixAt: (t: number) => LevelMix,
  pitchRef: number,
  rng: Rng,
): AudioFeatures {
  const fps = model.fps;
  const n = Math.round(duration * fps);
  const pitchHz = new Float64Array(n);
  const energy = new Float64Array(n);
  const voicedState = (s: PlannerState) => s.voicedShare >= 0.5;
  // Position of each phone within its bout, among the phones its contour's effects cover.
  const nBouts = phones.reduce((a, p) => Math.max(a, p.bout + 1), 0);
  const boutPitch = Array.from({ length: nBouts }, () => rng.normal(0, model.pitch.boutSd));
  const boutEnergy = Array.from({ length: nBouts }, () => rng.normal(0, model.energy.boutSd));
  const position = (i: number, inScope: (p: PlannedPhone) => boolean): number => {
    const b = phones[i].bout;
    let before = 0;
    let total = 0;
    for (let j = 0; j < phones.length; j++)
      if (phones[j].bout === b && inScope(phones[j])) {
        if (j < i) before++;
        total++;
      }
    return total > 1 ? before / (total - 1) - 0.5 : 0;
  };
  const isVoiced = (p: PlannedPhone) => voicedState(model.states[p.state]);
  const isSounding = (p: PlannedPhone) => p.label !== 'sil';
  const E = model.energy;
  const P = model.pitch;
  phones.forEach((p, i) => {
    const st = model.states[p.state];
    const m = mixAt(p.start);
    const a = Math.max(0, Math.round(p.start * fps));
    const b = Math.min(n, Math.round(p.end * fps));
    let eMean = lerp(st.energyDb, m);
    if (p.bout >= 0 && isSounding(p))
      eMean += boutEnergy[p.bout] + E.declination * position(i, isSounding) + rng.normal(0, E.phoneSd);
    for (let k = a; k < b; k++)
      energy[k] = E.refDb + eMean + shapeAt(st.energyShape, (k - a + 0.5) / (b - a));
    if (!voicedState(st) || b <= a) return;
    let st0 = lerp(st.pitchSt, m) + rng.normal(0, P.phoneSd);
    if (p.bout >= 0) st0 += boutPitch[p.bout] + P.declination * position(i, isVoiced);
    const len = b - a;
    const unvoiced = Math.floor(((1 - st.voicedShare) * len) / 2);
    for (let k = a + unvoiced; k < b - unvoiced; k++) {
      const semis = st0 + shapeAt(st.pitchShape, (k - a + 0.5) / len);
      pitchHz[k] = Math.min(HIGHEST_F0, Math.max(LOWEST_F0, pitchRef * pow(2, semis / 12)));
    }
  });
  // Energy is a windowed measure (Praat's 64 ms window): a 3-frame average keeps phone boundaries from
  // stepping more sharply than any analysed recording does.
  const energyDb = new Float64Array(n);
  const floor = E.refDb + E.silenceFloorDb;
  for (let k = 0; k < n; k++) {
    const lo = Math.max(0, k - 1);
    const hi = Math.min(n - 1, k + 1);
    let s = 0;
    for (let j = lo; j <= hi; j++) s += energy[j];
    energyDb[k] = Math.max(floor, s / (hi - lo + 1));
  }
  return { fps, pitchHz, energyDb };
}

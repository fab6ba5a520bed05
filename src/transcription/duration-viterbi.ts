/**
 * Duration-aware decoding: an explicit-duration HMM (hidden semi-Markov model) Viterbi over the
 * phone inventory, in the hybrid NN/HMM way: the frame score of phone j is the scaled likelihood
 *   e_t(j) = kappa * (log P(j | x_t) - log P(j)),
 * a segment of phone j over frames [s, s + d) scores sum e + w_d log p_j(d), and a segment
 * following phone i adds w_a log a_ij. Durations are a discretised log-normal per phone,
 * truncated to [minFrames, maxFrames] and renormalised there; longer phones are covered by a
 * self-transition whose probability is learned (share of corpus phones longer than maxFrames).
 *
 * delta_t(j) = max_{d in [min_j, max_j], d <= t} [ C_t(j) - C_{t-d}(j) + w_d log p_j(d)
 *              + (t = d ? log pi_j : max_i delta_{t-d}(i) + w_a log a_ij) ]
 * with C the cumulative frame scores: O(T K maxD + T K^2).
 */

import { kernelForward } from './viterbi-kernel.ts';

export interface DurationDistribution {
  minFrames: number;
  maxFrames: number;
  /** Mean and sd of log(duration in frames). */
  logMean: number;
  logSd: number;
}

export interface SegmentModel {
  /** Number of classes (the classifier's output order). */
  nClasses: number;
  /** Classes the decoder may use (seen in training). */
  active: boolean[];
  /** log P(class) over training frames: divides the posteriors into scaled likelihoods. */
  logPrior: number[];
  /** log P(first phone). */
  logInitial: number[];
  /** logTransition[i][j] = log P(next segment j | segment i), self-transitions included. */
  logTransition: number[][];
  durations: DurationDistribution[];
}

export interface DecodeOptions {
  /** kappa: weight of the frame scores (frames are correlated, so < 1 is usual). */
  acousticScale?: number;
  durationWeight?: number;
  transitionWeight?: number;
}

export interface FrameSegment {
  label: number;
  /** First frame (inclusive) and end frame (exclusive). */
  start: number;
  end: number;
}

export const DEFAULT_DECODE: Required<DecodeOptions> = {
  acousticScale: 1,
  durationWeight: 1,
  transitionWeight: 1,
};

const NEG = Number.NEGATIVE_INFINITY;

/** log p(d) for d = 0..maxFrames (entries below minFrames are -Infinity). */
export function durationLogTable(dist: DurationDistribution): Float64Array {
  const table = new Float64Array(dist.maxFrames + 1).fill(NEG);
  const sd = Math.max(dist.logSd, 0.05);
  let z = 0;
  const raw: number[] = [];
  for (let d = dist.minFrames; d <= dist.maxFrames; d++) {
    // Log-normal density at d (the 1/d Jacobian included), then normalised over the support.
    const u = (Math.log(d) - dist.logMean) / sd;
    const v = Math.exp(-0.5 * u * u) / d;
    raw.push(v);
    z += v;
  }
  for (let d = dist.minFrames; d <= dist.maxFrames; d++) {
    const p = raw[d - dist.minFrames] / z;
    table[d] = p > 0 ? Math.log(p) : -700;
  }
  return table;
}

/**
 * Best segmentation of T frames of class posteriors (T x nClasses, rows sum to 1).
 * When T is shorter than every allowed duration, minimum durations are relaxed to 1 frame so a
 * result always exists; T = 0 gives [].
 */
export function decodeSegments(
  posteriors: Float32Array,
  T: number,
  model: SegmentModel,
  options: DecodeOptions = {},
): FrameSegment[] {
  if (T <= 0) return [];
  const o = { ...DEFAULT_DECODE, ...options };
  let segs = viterbi(posteriors, T, model, o, false);
  if (segs === null) segs = viterbi(posteriors, T, model, o, true);
  if (segs === null) {
    // Unreachable unless no class is active: fall back to the frame-wise argmax class.
    const best = argmaxMean(posteriors, T, model.nClasses);
    return [{ label: best, start: 0, end: T }];
  }
  return mergeSegments(segs);
}

function argmaxMean(p: Float32Array, T: number, K: number): number {
  const s = new Float64Array(K);
  for (let t = 0; t < T; t++) for (let j = 0; j < K; j++) s[j] += p[t * K + j];
  let b = 0;
  for (let j = 1; j < K; j++) if (s[j] > s[b]) b = j;
  return b;
}

/** Joins adjacent segments of the same class (the paper sums repeated phones into one). */
function mergeSegments(segs: FrameSegment[]): FrameSegment[] {
  const out: FrameSegment[] = [];
  for (const s of segs) {
    const last = out[out.length - 1];
    if (last && last.label === s.label && last.end === s.start) last.end = s.end;
    else out.push({ ...s });
  }
  return out;
}

function viterbi(
  posteriors: Float32Array,
  T: number,
  model: SegmentModel,
  o: Required<DecodeOptions>,
  relaxMin: boolean,
): FrameSegment[] | null {
  const K = model.nClasses;
  const act: number[] = [];
  for (let j = 0; j < K; j++) if (model.active[j]) act.push(j);
  if (act.length === 0) return null;
  const A = act.length;
  const T1 = T + 1;
  // Per active class a, along time (class-major, so the duration loop reads memory in order):
  // cum[a * T1 + t] = C_t(j) = sum_{s < t} e_s(j); entry[a * T1 + s] = best score to start a
  // segment of j at frame s, entryFrom its previous class.
  const cum = new Float64Array(A * T1);
  for (let a = 0; a < A; a++) {
    const j = act[a];
    const base = a * T1;
    const lp = model.logPrior[j];
    for (let t = 0; t < T; t++) {
      const p = Math.max(posteriors[t * K + j], 1e-12);
      cum[base + t + 1] = cum[base + t] + o.acousticScale * (Math.log(p) - lp);
    }
  }
  // w_d log p_j(d) per duration, and w_a log a_ij (flat), computed once.
  const dMin = new Int32Array(A);
  const dMax = new Int32Array(A);
  const wDur: Float64Array[] = [];
  for (let a = 0; a < A; a++) {
    const j = act[a];
    const table = durationLogTable(relaxMin ? { ...model.durations[j], minFrames: 1 } : model.durations[j]);
    const w = new Float64Array(table.length);
    for (let d = 0; d < table.length; d++) w[d] = table[d] === NEG ? NEG : o.durationWeight * table[d];
    let lo = 1;
    while (lo < table.length && table[lo] === NEG) lo++;
    dMin[a] = lo;
    dMax[a] = model.durations[j].maxFrames;
    wDur.push(w);
  }
  const wTrans = new Float64Array(A * A);
  for (let ai = 0; ai < A; ai++)
    for (let aj = 0; aj < A; aj++)
      wTrans[ai * A + aj] = o.transitionWeight * model.logTransition[act[ai]][act[aj]];
  // delta[t * K + j]: best score of a path whose last segment is j and ends at frame t (exclusive).
  const delta = new Float64Array(T1 * K).fill(NEG);
  const backD = new Int32Array(T1 * K);
  const backPrev = new Int32Array(T1 * K).fill(-1);
  const initial = Float64Array.from(act, (j) => model.logInitial[j]);
  const k = kernelForward({ A, T, cum, initial, wDur, dMin, dMax, wTrans });
  if (k) {
    // The kernel's rows are over the active classes: back to class indices.
    for (let t = 1; t <= T; t++)
      for (let a = 0; a < A; a++) {
        const j = act[a];
        delta[t * K + j] = k.delta[t * A + a];
        backD[t * K + j] = k.backD[t * A + a];
        const p = k.backPrev[t * A + a];
        backPrev[t * K + j] = p < 0 ? -1 : act[p];
      }
  } else forwardJs(T, K, act, cum, initial, wDur, dMin, dMax, wTrans, delta, backD, backPrev);
  let bestJ = -1;
  let best = NEG;
  for (const j of act) {
    if (delta[T * K + j] > best) {
      best = delta[T * K + j];
      bestJ = j;
    }
  }
  if (bestJ < 0) return null;
  const segs: FrameSegment[] = [];
  let t = T;
  let j = bestJ;
  while (t > 0 && j >= 0) {
    const d = backD[t * K + j];
    const prev = backPrev[t * K + j];
    segs.push({ label: j, start: t - d, end: t });
    t -= d;
    j = prev;
  }
  segs.reverse();
  return segs;
}

/** The forward recursion (viterbi-kernel.ts runs the same in WebAssembly): fills delta, backD, backPrev. */
function forwardJs(
  T: number,
  K: number,
  act: readonly number[],
  cum: Float64Array,
  initial: Float64Array,
  wDur: readonly Float64Array[],
  dMin: Int32Array,
  dMax: Int32Array,
  wTrans: Float64Array,
  delta: Float64Array,
  backD: Int32Array,
  backPrev: Int32Array,
): void {
  const A = act.length;
  const T1 = T + 1;
  const entry = new Float64Array(A * T1).fill(NEG);
  const entryFrom = new Int32Array(A * T1).fill(-1);
  for (let a = 0; a < A; a++) entry[a * T1] = initial[a];
  for (let t = 1; t <= T; t++) {
    for (let a = 0; a < A; a++) {
      const j = act[a];
      const w = wDur[a];
      const base = a * T1;
      const dHi = Math.min(dMax[a], t);
      let best = NEG;
      let bestD = 0;
      const ct = cum[base + t];
      // From dMin on the duration scores are finite, and an unreachable start (entry -Infinity)
      // gives v = -Infinity, which never beats best: no checks needed in this, the hot loop.
      for (let d = dMin[a]; d <= dHi; d++) {
        const s = base + t - d;
        const v = entry[s] + ct - cum[s] + w[d];
        if (v > best) {
          best = v;
          bestD = d;
        }
      }
      delta[t * K + j] = best;
      backD[t * K + j] = bestD;
      if (best !== NEG) backPrev[t * K + j] = entryFrom[base + t - bestD];
    }
    if (t < T) {
      for (let aj = 0; aj < A; aj++) {
        let best = NEG;
        let from = -1;
        for (let ai = 0; ai < A; ai++) {
          const di = delta[t * K + act[ai]];
          if (di === NEG) continue;
          const v = di + wTrans[ai * A + aj];
          if (v > best) {
            best = v;
            from = act[ai];
          }
        }
        entry[aj * T1 + t] = best;
        entryFrom[aj * T1 + t] = from;
      }
    }
  }
}

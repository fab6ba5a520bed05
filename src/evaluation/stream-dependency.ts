/**
 * Dependency between the 6 streams (paper section 4.1, "Investigating Relation between Head and
 * Torso"): for every generator, decode each stream of each of its realizations with that
 * generator's LHMM (Viterbi), pool the frames, and for each of the 15 stream pairs build the
 * contingency table of simultaneously occupied states; chi-square test, normalized MI I(X;Y)/H(X)
 * (X = the pair's first stream, both directions kept), Cramer's V, and, since frames are strongly
 * autocorrelated, the circular-shift permutation p-value of ../shared/algorithms.md 5.1.
 */
import type { GeneratorKey } from '../core/phonemes.ts';
import type { Rng } from '../core/prng.ts';
import { N_STREAMS, STREAMS } from '../core/streams.ts';
import type { LhmmParams } from '../models/model-types.ts';
import { compileTopology, flattenRows, viterbi } from '../models/forward-backward.ts';
import { gaussianLogEmissions } from '../models/gaussian.ts';
import { chiSquareIndependence, circularShiftTest, contingency } from './stats/chi-square.ts';
import { miSummary, mutualInformation } from './stats/mutual-information.ts';
import { median } from '../core/median.ts';

/** Most likely LHMM state path of a stream segment. */
function decodeStates(lhmm: LhmmParams, y: ArrayLike<number>): Int32Array {
  const topo = compileTopology(lhmm.succ);
  const trans = flattenRows(topo, lhmm.A);
  return viterbi(topo, lhmm.pi, gaussianLogEmissions(y, lhmm.means, lhmm.sds), y.length, trans, 0).path;
}

export interface PairDependency {
  a: string;
  b: string;
  n: number;
  chi2: number;
  df: number;
  pValue: number;
  /** Circular-shift permutation p-value (NaN when the pooled sequence is too short to shift by 1 s). */
  pPermutation: number;
  /** Segment-shuffle permutation p-value (NaN with fewer than 4 realizations). */
  pSegmentShuffle: number;
  /** I(X;Y)/H(X) with X = stream a, and I/H(Y). */
  nmiAB: number;
  nmiBA: number;
  /** Mean NMI (a given b) under the circular-shift null: the plug-in bias to compare with. */
  nullNmiAB: number;
  cramersV: number;
  /** Fraction of cells with expected count >= 5 (Cochran wants >= 0.8). */
  cochran: number;
}

export interface GeneratorDependency {
  key: GeneratorKey;
  frames: number;
  realizations: number;
  pairs: PairDependency[];
}

/** Tests all stream pairs of one generator's pooled state sequences. */
function pairDependencies(
  states: Int32Array[],
  nStates: number[],
  rng: Rng,
  permutations: number,
  minLag: number,
  /** Lengths of the pooled realizations, in order (for the segment-shuffle test); omitted = not run. */
  segmentLengths?: readonly number[],
): PairDependency[] {
  const split = (x: Int32Array): Int32Array[] => {
    const out: Int32Array[] = [];
    let o = 0;
    for (const len of segmentLengths ?? []) {
      out.push(x.subarray(o, o + len));
      o += len;
    }
    return out;
  };
  const segs = segmentLengths ? states.map(split) : null;
  const out: PairDependency[] = [];
  for (let i = 0; i < N_STREAMS; i++) {
    for (let j = i + 1; j < N_STREAMS; j++) {
      const t = contingency(states[i], states[j], nStates[i], nStates[j]);
      const chi = chiSquareIndependence(t);
      const mi = miSummary(t);
      const perm =
        permutations > 0
          ? circularShiftTest(
              states[i],
              states[j],
              nStates[i],
              nStates[j],
              rng.fork(`${i}-${j}`),
              permutations,
              minLag,
            )
          : null;
      out.push({
        a: STREAMS[i],
        b: STREAMS[j],
        n: chi.n,
        chi2: chi.statistic,
        df: chi.df,
        pValue: chi.pValue,
        pPermutation: perm ? perm.pValue : Number.NaN,
        pSegmentShuffle: segs
          ? segmentShuffleTest(
              segs[i],
              segs[j],
              nStates[i],
              nStates[j],
              rng.fork(`seg:${i}-${j}`),
              permutations,
            )
          : Number.NaN,
        nmiAB: mi.nmiX,
        nmiBA: mi.nmiY,
        nullNmiAB: perm ? perm.nullMeanNmi : Number.NaN,
        cramersV: chi.cramersV,
        cochran: chi.fractionExpectedAtLeast5,
      });
    }
  }
  return out;
}

/**
 * Segment-shuffle permutation test: the null pairs stream X of one realization with stream Y of another
 * realization of the same generator (of similar length: shuffled within blocks of 8 after sorting by
 * length), both aligned at the segment start and cut to the shorter one. Unlike the circular shift it
 * keeps what realizations share by construction (the time since the segment start, the generator), so
 * independent chains pooled over segments are not flagged. Statistic: plug-in MI; the null's shorter
 * pairs have a larger plug-in bias, which makes the test conservative. p = (1 + #{MI_null >= MI_obs})/(1 + nPerm).
 */
export function segmentShuffleTest(
  xs: readonly Int32Array[],
  ys: readonly Int32Array[],
  nx: number,
  ny: number,
  rng: Rng,
  nPerm: number,
): number {
  const m = xs.length;
  if (m < 4 || nPerm <= 0) return Number.NaN;
  const table = (pairOf: (i: number) => number) => {
    const t: number[][] = Array.from({ length: nx }, () => new Array<number>(ny).fill(0));
    for (let i = 0; i < m; i++) {
      const x = xs[i];
      const y = ys[pairOf(i)];
      const n = Math.min(x.length, y.length);
      for (let k = 0; k < n; k++) t[x[k]][y[k]]++;
    }
    return t;
  };
  const obs = mutualInformation(table((i) => i));
  const order = Array.from({ length: m }, (_, i) => i).sort((a, b) => xs[a].length - xs[b].length || a - b);
  const perm = new Int32Array(m);
  let ge = 0;
  for (let k = 0; k < nPerm; k++) {
    for (let b0 = 0; b0 < m; b0 += 8) {
      const block = order.slice(b0, Math.min(m, b0 + 8));
      const shuffled = block.slice();
      for (let j = shuffled.length - 1; j > 0; j--) {
        const r = rng.int(j + 1);
        [shuffled[j], shuffled[r]] = [shuffled[r], shuffled[j]];
      }
      for (let j = 0; j < block.length; j++) perm[block[j]] = shuffled[j];
    }
    if (mutualInformation(table((i) => perm[i])) >= obs - 1e-12) ge++;
  }
  return (1 + ge) / (1 + nPerm);
}

export interface DependencySegment {
  key: GeneratorKey;
  /** The 6 stream segments (the realization's own frames). */
  streams: ArrayLike<number>[];
}

export interface DependencyOptions {
  permutations: number;
  /** Minimum circular shift (frames), default 125 = 1 s. */
  minLag: number;
  /** Generators with fewer pooled frames are reported but not tested. */
  minFrames: number;
}

/** Decodes and tests every generator that has an LHMM for all 6 streams. */
export function streamDependency(
  segments: readonly DependencySegment[],
  lhmmOf: (key: GeneratorKey, stream: number) => LhmmParams | null,
  rng: Rng,
  opts: DependencyOptions,
): GeneratorDependency[] {
  const byKey = new Map<GeneratorKey, DependencySegment[]>();
  for (const s of segments) {
    const l = byKey.get(s.key) ?? [];
    l.push(s);
    byKey.set(s.key, l);
  }
  const out: GeneratorDependency[] = [];
  for (const [key, segs] of [...byKey.entries()].sort((x, y) => (x[0] < y[0] ? -1 : 1))) {
    const models = Array.from({ length: N_STREAMS }, (_, c) => lhmmOf(key, c));
    if (models.some((m) => m === null)) continue;
    const frames = segs.reduce((a, s) => a + s.streams[0].length, 0);
    const states = models.map((m, c) => {
      const all = new Int32Array(frames);
      let o = 0;
      for (const s of segs) {
        all.set(decodeStates(m!, s.streams[c]), o);
        o += s.streams[c].length;
      }
      return all;
    });
    const pairs =
      frames >= opts.minFrames
        ? pairDependencies(
            states,
            models.map((m) => m!.nStates),
            rng.fork(key),
            opts.permutations,
            opts.minLag,
            segs.map((sg) => sg.streams[0].length),
          )
        : [];
    out.push({ key, frames, realizations: segs.length, pairs });
  }
  return out;
}

export interface DependencySummary {
  generatorsTested: number;
  pairs: number;
  /** Pairs with the asymptotic chi-square p < 0.001 (the paper's criterion). */
  dependentChi2: number;
  /** Pairs with permutation p <= the smallest attainable value 1/(permutations+1), and p < 0.01. */
  dependentPermMin: number;
  dependentPerm01: number;
  permutationsTested: number;
  /** Pairs with segment-shuffle p < 0.01, out of those tested. */
  dependentSegmentShuffle01: number;
  segmentShuffleTested: number;
  /** Range and median of NMI over pairs (both directions). */
  nmiMin: number;
  nmiMax: number;
  nmiMedian: number;
  /** Median of the circular-shift null NMI (what NMI a pair without dependency shows). */
  nullNmiMedian: number;
  cramersVMedian: number;
}

export function summarizeDependency(
  gens: readonly GeneratorDependency[],
  permutations: number,
): DependencySummary {
  const pairs = gens.flatMap((g) => g.pairs);
  const nmis = pairs.flatMap((p) => [p.nmiAB, p.nmiBA]);
  const permTested = pairs.filter((p) => Number.isFinite(p.pPermutation));
  const pMin = 1 / (permutations + 1);
  return {
    generatorsTested: gens.filter((g) => g.pairs.length > 0).length,
    pairs: pairs.length,
    dependentChi2: pairs.filter((p) => p.pValue < 0.001).length,
    dependentPermMin: permTested.filter((p) => p.pPermutation <= pMin + 1e-12).length,
    dependentPerm01: permTested.filter((p) => p.pPermutation < 0.01).length,
    permutationsTested: permTested.length,
    dependentSegmentShuffle01: pairs.filter((p) => p.pSegmentShuffle < 0.01).length,
    segmentShuffleTested: pairs.filter((p) => Number.isFinite(p.pSegmentShuffle)).length,
    nmiMin: nmis.length ? Math.min(...nmis) : Number.NaN,
    nmiMax: nmis.length ? Math.max(...nmis) : Number.NaN,
    nmiMedian: median(nmis.filter(Number.isFinite)),
    nullNmiMedian: median(pairs.map((p) => p.nullNmiAB).filter(Number.isFinite)),
    cramersVMedian: median(pairs.map((p) => p.cramersV).filter(Number.isFinite)),
  };
}

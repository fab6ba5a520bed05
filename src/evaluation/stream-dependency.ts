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
import { miSummary } from './stats/mutual-information.ts';

/** Most likely LHMM state path of a stream segment. */
export function decodeStates(lhmm: LhmmParams, y: ArrayLike<number>): Int32Array {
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
export function pairDependencies(
  states: Int32Array[],
  nStates: number[],
  rng: Rng,
  permutations: number,
  minLag: number,
): PairDependency[] {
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
  /** Range and median of NMI over pairs (both directions). */
  nmiMin: number;
  nmiMax: number;
  nmiMedian: number;
  /** Median of the circular-shift null NMI (what NMI a pair without dependency shows). */
  nullNmiMedian: number;
  cramersVMedian: number;
}

function median(v: number[]): number {
  const s = v.filter(Number.isFinite).sort((a, b) => a - b);
  if (!s.length) return Number.NaN;
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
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
    nmiMin: nmis.length ? Math.min(...nmis) : Number.NaN,
    nmiMax: nmis.length ? Math.max(...nmis) : Number.NaN,
    nmiMedian: median(nmis),
    nullNmiMedian: median(pairs.map((p) => p.nullNmiAB)),
    cramersVMedian: median(pairs.map((p) => p.cramersV)),
  };
}

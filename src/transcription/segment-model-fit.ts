/**
 * Estimates the decoder's SegmentModel from reference transcriptions: class priors from frame
 * counts, initial and transition probabilities from phone bigrams (adjacent repeats merged, as
 * the paper does), per-phone log-normal durations with a learned support.
 */
import type { DurationDistribution, FrameSegment, SegmentModel } from './duration-viterbi.ts';

/** Upper bound on the explicit duration range (2 s at 125 fps); longer phones use self-transitions. */
const MAX_DURATION_FRAMES = 250;
const MIN_SAMPLES = 8;

function quantile(sorted: number[], q: number): number {
  if (sorted.length === 0) return Number.NaN;
  const i = Math.min(sorted.length - 1, Math.max(0, Math.floor(q * (sorted.length - 1))));
  return sorted[i];
}

function fitDuration(ds: number[]): DurationDistribution {
  const sorted = [...ds].sort((a, b) => a - b);
  const logs = sorted.map((d) => Math.log(d));
  const mean = logs.reduce((a, b) => a + b, 0) / logs.length;
  const sd = Math.sqrt(logs.reduce((a, b) => a + (b - mean) ** 2, 0) / Math.max(1, logs.length - 1));
  const minFrames = Math.max(1, Math.floor(0.7 * quantile(sorted, 0.02)));
  const maxFrames = Math.min(
    MAX_DURATION_FRAMES,
    Math.max(minFrames + 2, Math.ceil(1.3 * quantile(sorted, 0.98))),
  );
  return { minFrames, maxFrames, logMean: mean, logSd: Math.max(0.15, sd) };
}

/**
 * @param sequences reference segments per recording, in frames (merged or not: repeats are merged here)
 * @param nClasses size of the label set
 */
export function fitSegmentModel(sequences: FrameSegment[][], nClasses: number): SegmentModel {
  const K = nClasses;
  const frameCounts = new Float64Array(K);
  const initial = new Float64Array(K);
  const bigram = Array.from({ length: K }, () => new Float64Array(K));
  const durs: number[][] = Array.from({ length: K }, () => []);
  for (const seq of sequences) {
    const merged: FrameSegment[] = [];
    for (const s of seq) {
      if (s.end <= s.start) continue;
      const last = merged[merged.length - 1];
      if (last && last.label === s.label) last.end = s.end;
      else merged.push({ ...s });
    }
    merged.forEach((s, i) => {
      frameCounts[s.label] += s.end - s.start;
      durs[s.label].push(s.end - s.start);
      if (i === 0) initial[s.label]++;
      else bigram[merged[i - 1].label][s.label]++;
    });
  }
  const totalFrames = frameCounts.reduce((a, b) => a + b, 0);
  const active = Array.from(frameCounts, (c) => c > 0);
  const nActive = active.filter(Boolean).length;
  const logPrior = Array.from(frameCounts, (c) =>
    c > 0 ? Math.log(c / totalFrames) : Number.NEGATIVE_INFINITY,
  );
  const initTotal = initial.reduce((a, b) => a + b, 0) + 0.5 * nActive;
  const logInitial = Array.from(initial, (c, j) =>
    active[j] ? Math.log((c + 0.5) / initTotal) : Number.NEGATIVE_INFINITY,
  );
  // Pooled durations of all non-first classes stand in for classes with too few examples.
  const pooled = durs.slice(1).flat();
  const durations = durs.map((ds) =>
    fitDuration(ds.length >= MIN_SAMPLES ? ds : pooled.length ? pooled : ds.length ? ds : [10]),
  );
  const logTransition = bigram.map((row, i) => {
    const out = new Array<number>(K).fill(Number.NEGATIVE_INFINITY);
    if (!active[i]) return out;
    const n = durs[i].length;
    const longer = durs[i].filter((d) => d > durations[i].maxFrames).length;
    const pSelf = Math.max(0.005, n > 0 ? longer / n : 0);
    let sum = 0;
    for (let j = 0; j < K; j++) if (active[j] && j !== i) sum += row[j] + 0.1;
    for (let j = 0; j < K; j++) {
      if (!active[j]) continue;
      out[j] = j === i ? Math.log(pSelf) : Math.log(((1 - pSelf) * (row[j] + 0.1)) / sum);
    }
    return out;
  });
  return { nClasses: K, active, logPrior, logInitial, logTransition, durations };
}

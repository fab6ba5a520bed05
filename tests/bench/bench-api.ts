/**
 * What a benchmark file returns. Each `tests/bench/<topic>.bench.ts` default-exports an async
 * function producing figures; `npm run bench` runs them and prints each figure beside the stored
 * reference run (tests/bench/reference.json) and their ratio. `baseline` is an in-run comparison
 * (e.g. hmmlearn or Praat measured in the same run on the same data).
 */
export interface BenchFigure {
  /** Stable id, e.g. 'corpus.generate.seconds'. */
  id: string;
  /** What a reader sees. */
  label: string;
  value: number;
  unit: string;
  /** Which direction is better, for the ratio's reading. */
  better: 'lower' | 'higher';
  /** Same-run comparison: the other system's figure. */
  baseline?: { label: string; value: number };
  note?: string;
}

export type Bench = (args: { quick: boolean }) => Promise<BenchFigure[]>;

/** Wall-clock seconds of an async function (best of `repeat`). */
export async function timeIt<T>(
  fn: () => T | Promise<T>,
  repeat = 1,
): Promise<{ seconds: number; result: T }> {
  let best = Number.POSITIVE_INFINITY;
  let result: T | undefined;
  for (let i = 0; i < repeat; i++) {
    const t0 = performance.now();
    result = await fn();
    best = Math.min(best, (performance.now() - t0) / 1000);
  }
  return { seconds: best, result: result as T };
}

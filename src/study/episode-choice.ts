/**
 * Which held-out episodes become the study's samples: the k episodes whose durations best match the
 * paper's clip lengths (9, 10, 18, 26 and 27 s), minimising the summed |duration - target|. With both
 * lists sorted the best matching is order-preserving, so a small DP over the sorted episodes finds it.
 */
export const PAPER_DURATIONS_S = [9, 10, 18, 26, 27] as const;

export interface DurationCandidate {
  id: string;
  durationS: number;
}

export function chooseByDuration<T extends DurationCandidate>(
  cands: readonly T[],
  targets: readonly number[],
): T[] {
  const c = [...cands].sort((a, b) => a.durationS - b.durationS || (a.id < b.id ? -1 : 1));
  const t = [...targets].sort((a, b) => a - b);
  const k = Math.min(t.length, c.length);
  const tt = t.slice(t.length - k); // fewer episodes than targets: match the longest targets
  const n = c.length;
  // best[i][j]: cost of matching the first j targets within the first i episodes.
  const best = Array.from({ length: n + 1 }, () => new Array<number>(k + 1).fill(Number.POSITIVE_INFINITY));
  const take = Array.from({ length: n + 1 }, () => new Array<boolean>(k + 1).fill(false));
  for (let i = 0; i <= n; i++) best[i][0] = 0;
  for (let i = 1; i <= n; i++)
    for (let j = 1; j <= Math.min(i, k); j++) {
      const skip = best[i - 1][j];
      const use = best[i - 1][j - 1] + Math.abs(c[i - 1].durationS - tt[j - 1]);
      if (use <= skip) {
        best[i][j] = use;
        take[i][j] = true;
      } else best[i][j] = skip;
    }
  const out: T[] = [];
  for (let i = n, j = k; j > 0; i--) {
    if (take[i][j]) {
      out.push(c[i - 1]);
      j--;
    }
  }
  return out.reverse();
}

/**
 * The Loop HMM topology of paper section 3 (Fig. 1) and ../shared/algorithms.md 1.1:
 * every state may stay, move on, or (with a small probability) step back; the last state loops to
 * the first so that the chain can repeat one shake. Successors are listed in a fixed order so that
 * k = 0 is always "self", k = 1 "next" (the loop edge for the last state) and k = 2 "previous".
 */
export function loopSuccessors(nStates: number, withPrevious = true): number[][] {
  if (!Number.isInteger(nStates) || nStates < 1) throw new RangeError(`nStates must be >= 1, got ${nStates}`);
  if (nStates === 1) return [[0]];
  if (nStates === 2)
    return [
      [0, 1],
      [1, 0],
    ];
  const succ: number[][] = [];
  for (let i = 0; i < nStates; i++) {
    const next = (i + 1) % nStates;
    const row = [i, next];
    if (withPrevious && i > 0 && i - 1 !== next) row.push(i - 1);
    succ.push(row);
  }
  return succ;
}

/** Initial LHMM transitions for a loop topology: mostly stay, then move on, rarely go back. */
export function loopInitialTransitions(succ: number[][], stay = 0.6, back = 0.05): number[][] {
  return succ.map((row) => {
    if (row.length === 1) return [1];
    if (row.length === 2) return [stay, 1 - stay];
    return [stay, 1 - stay - back, back];
  });
}

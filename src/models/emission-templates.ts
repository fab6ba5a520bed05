/**
 * Emission templates for the Loop HMM (paper section 3, Fig. 1): which of the M interval Gaussians each
 * of the N chain states emits, chosen so that walking the chain from the first to the last state traces
 * one shake (mid -> high -> mid -> low -> back to mid through the loop). The paper sets this by hand; we
 * offer a few and keep, per generator and stream, the one with the best penalised training likelihood.
 *
 * The sine templates sample one period: state k emits interval round(c + a * c * sin(2 pi k / N)) with
 * c = (M - 1) / 2 and amplitude fraction a (a < 1 leaves the outer intervals unused by the shake, so
 * those templates model a small shake around the middle of the range).
 */
export interface EmissionTemplate {
  name: string;
  /** N chain states */
  nStates: number;
  /** M interval Gaussians partitioning the stream's range */
  nIntervals: number;
  /** assign[k] = interval index emitted by state k */
  assign: number[];
  /** Successors per state (loop-topology.ts order: self, next, third edge); default loopSuccessors(nStates). */
  succ?: number[][];
  /**
   * The LHMM M-step's bounds on the next and third edges (loop-hmm.ts BaumWelchOptions maxBack / minNext)
   * when this topology needs others than the loop's (a ladder moves down as freely as up).
   */
  bounds?: { maxBack: number; minNext: number };
}

export function sineTemplate(nStates: number, nIntervals: number, amplitude = 1): EmissionTemplate {
  const c = (nIntervals - 1) / 2;
  const assign = Array.from({ length: nStates }, (_, k) =>
    Math.round(c + amplitude * c * Math.sin((2 * Math.PI * k) / nStates) + 1e-9),
  );
  const a = amplitude === 1 ? '' : `a${amplitude}`;
  return { name: `sine${nStates}x${nIntervals}${a}`, nStates, nIntervals, assign };
}

/** The paper's Figure 1 pattern p2 p3 p2 p1 and a few finer shakes. */
export const DEFAULT_TEMPLATES: readonly EmissionTemplate[] = [
  { name: 'mhml4', nStates: 4, nIntervals: 3, assign: [1, 2, 1, 0] },
  sineTemplate(6, 5),
  sineTemplate(8, 5),
  sineTemplate(8, 7),
  sineTemplate(12, 7),
  sineTemplate(12, 9, 0.5),
];

/**
 * Two loops of n states: a full-amplitude one (states 0..n-1) and a half-amplitude one (n..2n-1). Each
 * loop's first (mid) state has, as its third edge in place of a step back, a switch into the other loop's
 * second state. A single loop must pass through the extremes of the range on every cycle, so it makes a
 * small shake by parking near the middle; with the second loop the chain can keep shaking at the pulse
 * rate with a smaller swing. (The third edge keeps the loop's bound a_back <= 0.05, so a switch is rare
 * per frame: about one chance in seven per pass through the mid state at a 3-frame dwell.)
 */
export function twoRingTemplate(n: number, nIntervals: number): EmissionTemplate {
  if (!Number.isInteger(n) || n < 3) throw new RangeError(`a ring needs >= 3 states, got ${n}`);
  const succ: number[][] = [];
  for (let ring = 0; ring < 2; ring++)
    for (let k = 0; k < n; k++) {
      const i = ring * n + k;
      const next = ring * n + ((k + 1) % n);
      succ.push(k === 0 ? [i, next, (1 - ring) * n + 1] : [i, next, i - 1]);
    }
  const assign = [...sineTemplate(n, nIntervals).assign, ...sineTemplate(n, nIntervals, 0.5).assign];
  return { name: `ring${n}x${nIntervals}`, nStates: 2 * n, nIntervals, assign, succ };
}

/** Templates offered for the carried shake chains besides DEFAULT_TEMPLATES (not used by restart bundles). */
export const RING_TEMPLATES: readonly EmissionTemplate[] = [twoRingTemplate(8, 9)];

/**
 * A ladder of n levels for the posture band: state i emits interval i and moves one level up (next edge)
 * or down (third edge), with no bound on either. A loop must pass through the far side of its range
 * before it can come back, so it holds a lean only by parking and returns from it by going round; a
 * ladder leans, holds and comes back the way it went.
 */
export function ladderTemplate(n: number): EmissionTemplate {
  if (!Number.isInteger(n) || n < 2) throw new RangeError(`a ladder needs >= 2 levels, got ${n}`);
  const succ = Array.from({ length: n }, (_, i) =>
    i === 0 ? [0, 1] : i === n - 1 ? [i, i - 1] : [i, i + 1, i - 1],
  );
  return {
    name: `ladder${n}`,
    nStates: n,
    nIntervals: n,
    assign: Array.from({ length: n }, (_, i) => i),
    succ,
    bounds: { maxBack: 1, minNext: 0 },
  };
}

/** Templates offered for the carried sway chains besides DEFAULT_TEMPLATES. */
export const LADDER_TEMPLATES: readonly EmissionTemplate[] = [ladderTemplate(7), ladderTemplate(9)];

/** Every template a name can pick (templateByName, the training CLI's --shake-templates / --sway-templates). */
export const ALL_TEMPLATES: readonly EmissionTemplate[] = [
  ...DEFAULT_TEMPLATES,
  ...RING_TEMPLATES,
  ...LADDER_TEMPLATES,
];

/**
 * A listed template, or one built from its name's pattern: sine{N}x{M}, sine{N}x{M}a{fraction},
 * ring{n}x{M}, ladder{n} (N, n >= 3 states or 2 levels, M >= 2 intervals).
 */
export function templateByName(name: string): EmissionTemplate | undefined {
  const listed = ALL_TEMPLATES.find((t) => t.name === name);
  if (listed) return listed;
  const sine = /^sine(\d+)x(\d+)(?:a(0?\.\d+|1))?$/.exec(name);
  if (sine && +sine[1] >= 3 && +sine[2] >= 2) return sineTemplate(+sine[1], +sine[2], sine[3] ? +sine[3] : 1);
  const ring = /^ring(\d+)x(\d+)$/.exec(name);
  if (ring && +ring[1] >= 3 && +ring[2] >= 2) return twoRingTemplate(+ring[1], +ring[2]);
  const ladder = /^ladder(\d+)$/.exec(name);
  if (ladder && +ladder[1] >= 2) return ladderTemplate(+ladder[1]);
  return undefined;
}

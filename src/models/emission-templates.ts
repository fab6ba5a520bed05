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

export function templateByName(name: string): EmissionTemplate | undefined {
  return DEFAULT_TEMPLATES.find((t) => t.name === name);
}

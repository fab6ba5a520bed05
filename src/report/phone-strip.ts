/**
 * The phone strip of the figures (Vega-Lite, DOM-free): one rectangle per phone segment from `start`
 * to `end` seconds, above curves that share its time axis.
 */
export interface PhoneStripOptions {
  width: number;
  height: number;
  /** Segments with `start` and `end` (s) and the fields `color` (and `opacity`) read. */
  values: readonly object[];
  /** The time axis's scale (s), the curves' one. */
  scale: object;
  /** Axis title (null: none). */
  title: string | null;
  color: object;
  opacity?: object;
}

export function phoneStripPanel(o: PhoneStripOptions): object {
  return {
    width: o.width,
    height: o.height,
    data: { values: o.values },
    layer: [
      {
        mark: { type: 'rect', stroke: 'white', strokeWidth: 0.5 },
        encoding: {
          x: { field: 'start', type: 'quantitative', title: o.title, scale: o.scale },
          x2: { field: 'end' },
          color: o.color,
          ...(o.opacity ? { opacity: o.opacity } : {}),
        },
      },
    ],
  };
}

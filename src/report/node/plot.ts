/**
 * Node-only plotting: a Vega-Lite spec -> SVG (vega's headless renderer) -> PNG (resvg), so plots can
 * be written to reports/ and looked at. General helpers: any report can pass its own spec.
 */
import { mkdir, writeFile } from 'node:fs/promises';
import path from 'node:path';
import { Resvg } from '@resvg/resvg-js';
import * as vega from 'vega';
import { compile, type TopLevelSpec } from 'vega-lite';

export type { TopLevelSpec };

/** Render a Vega-Lite spec to an SVG string. */
export async function vegaLiteToSvg(spec: TopLevelSpec): Promise<string> {
  const vg = compile(spec).spec;
  const view = new vega.View(vega.parse(vg), { renderer: 'none' });
  try {
    return await view.toSVG();
  } finally {
    view.finalize();
  }
}

export interface PngOptions {
  /** Output width in pixels (height follows the aspect ratio); default: the SVG's own size. */
  width?: number;
  background?: string;
}

/** Rasterise an SVG string to PNG bytes with the system fonts. */
export function svgToPng(svg: string, options: PngOptions = {}): Uint8Array {
  const r = new Resvg(svg, {
    background: options.background ?? 'white',
    fitTo: options.width ? { mode: 'width', value: options.width } : { mode: 'original' },
    font: { loadSystemFonts: true, defaultFontFamily: 'DejaVu Sans', sansSerifFamily: 'DejaVu Sans' },
  });
  return r.render().asPng();
}

/** Render a spec and write `<out>.png` (and the SVG beside it when `svg` is set). Returns the PNG path. */
export async function writePlot(
  spec: TopLevelSpec,
  outPng: string,
  options: PngOptions & { svg?: boolean } = {},
): Promise<string> {
  const svg = await vegaLiteToSvg(spec);
  await mkdir(path.dirname(outPng), { recursive: true });
  await writeFile(outPng, svgToPng(svg, options));
  if (options.svg) await writeFile(outPng.replace(/\.png$/i, '') + '.svg', svg);
  return outPng;
}

/** Downsample a series for plotting: keep min and max of each bucket so peaks survive. */
export function minMaxDownsample(
  xs: ArrayLike<number>,
  ys: ArrayLike<number>,
  maxPoints: number,
): { x: number; y: number }[] {
  const n = ys.length;
  if (n <= maxPoints) return Array.from({ length: n }, (_, i) => ({ x: xs[i], y: ys[i] }));
  const buckets = Math.max(1, Math.floor(maxPoints / 2));
  const out: { x: number; y: number }[] = [];
  for (let b = 0; b < buckets; b++) {
    const i0 = Math.floor((b * n) / buckets);
    const i1 = Math.floor(((b + 1) * n) / buckets);
    let lo = i0;
    let hi = i0;
    for (let i = i0; i < i1; i++) {
      if (ys[i] < ys[lo]) lo = i;
      if (ys[i] > ys[hi]) hi = i;
    }
    const [a, c] = lo < hi ? [lo, hi] : [hi, lo];
    out.push({ x: xs[a], y: ys[a] });
    if (c !== a) out.push({ x: xs[c], y: ys[c] });
  }
  return out;
}

import { describe, expect, it } from 'vitest';
import { minMaxDownsample, svgToPng, type TopLevelSpec, vegaLiteToSvg } from '../../src/report/node/plot.ts';

describe('report plot helpers', () => {
  it('renders a Vega-Lite spec to SVG and then to a PNG of the requested width', async () => {
    const spec: TopLevelSpec = {
      width: 200,
      height: 100,
      data: { values: [0, 1, 2, 3].map((x) => ({ x, y: x * x })) },
      mark: 'line',
      encoding: { x: { field: 'x', type: 'quantitative' }, y: { field: 'y', type: 'quantitative' } },
    };
    const svg = await vegaLiteToSvg(spec);
    expect(svg.startsWith('<svg')).toBe(true);
    expect(svg).toContain('<path');
    const png = svgToPng(svg, { width: 400 });
    expect(Array.from(png.subarray(0, 8))).toEqual([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
    // IHDR width (big-endian, bytes 16-19).
    expect(new DataView(png.buffer, png.byteOffset).getUint32(16)).toBe(400);
  });

  it('minMaxDownsample keeps each bucket extremes in time order', () => {
    const n = 1000;
    const xs = Array.from({ length: n }, (_, i) => i);
    const ys = xs.map((i) => (i === 123 ? 50 : i === 777 ? -50 : Math.sin(i / 10)));
    const d = minMaxDownsample(xs, ys, 100);
    expect(d.length).toBeLessThanOrEqual(100);
    expect(d.some((p) => p.x === 123 && p.y === 50)).toBe(true);
    expect(d.some((p) => p.x === 777 && p.y === -50)).toBe(true);
    for (let i = 1; i < d.length; i++) expect(d[i].x).toBeGreaterThan(d[i - 1].x);
    expect(minMaxDownsample([0, 1], [5, 6], 10)).toEqual([
      { x: 0, y: 5 },
      { x: 1, y: 6 },
    ]);
  });
});

/**
 * softmaxDraw2/3 decide with an approximate exp and fall back to Math.exp near a boundary: the index must
 * always be the one rng.categorical's arithmetic gives from the exact weights, including uniforms placed
 * on and next to the boundaries, weights that underflow, and ties.
 */
import { describe, expect, it } from 'vitest';
import { categoricalIndex, Rng } from '../../src/core/prng.ts';
import { softmaxDraw, softmaxDraw2, softmaxDraw3 } from '../../src/models/softmax-draw.ts';

function exactIndex(v: number[], u: number): number {
  const mx = Math.max(...v);
  return categoricalIndex(
    u,
    v.map((x) => (x - mx === 0 ? 1 : Math.exp(x - mx))),
  );
}

/** Uniforms on, and a few ulps around, each cumulative boundary of the exact weights. */
function boundaryUniforms(v: number[]): number[] {
  const mx = Math.max(...v);
  const p = v.map((x) => (x - mx === 0 ? 1 : Math.exp(x - mx)));
  const z = p.reduce((a, b) => a + b, 0);
  const out: number[] = [0, 1 - 2 ** -53];
  let acc = 0;
  for (const w of p) {
    acc += w;
    const u = acc / z;
    for (let k = -3; k <= 3; k++) out.push(Math.min(1 - 2 ** -53, Math.max(0, u + k * 2 ** -53)));
  }
  return out;
}

/** Every case where a draw differs from the exact one (checked all at once: 150k expects cost seconds). */
type Case = [what: string, v: number[], u: number, got: number, want: number];
function mismatches(cases: Iterable<Case>): string[] {
  const bad: string[] = [];
  for (const [what, v, u, got, want] of cases)
    if (got !== want) bad.push(`${what} ${v} u=${u}: ${got}, exact ${want}`);
  return bad;
}

describe('the softmax draws equal the exact categorical draw', () => {
  const rng = new Rng(77);
  const rows: number[][] = [
    [0, 0, 0],
    [0, -800, 0],
    [-800, 0, -1e-300],
    [3, 3 - 1e-12, -2],
    [0, -745.2, -708.1],
  ];
  for (let i = 0; i < 3000; i++) {
    const s = [0.1, 1, 5, 40, 400][i % 5];
    rows.push([rng.normal(0, s), rng.normal(0, s), rng.normal(0, s)]);
  }
  it('three-way rows, random and boundary uniforms', () => {
    const cases: Case[] = [];
    for (const v of rows) {
      const us = [...boundaryUniforms(v), rng.next(), rng.next()];
      for (const u of us) {
        const want = exactIndex(v, u);
        cases.push(['draw3', v, u, softmaxDraw3(v[0], v[1], v[2], u), want]);
        cases.push(['draw', v, u, softmaxDraw(Float64Array.from(v), 3, u), want]);
      }
    }
    expect(cases.length).toBeGreaterThan(60_000);
    expect(mismatches(cases)).toEqual([]);
  });
  it('two-way and longer rows', () => {
    const cases: Case[] = [];
    for (const v of rows) {
      const two = v.slice(0, 2);
      for (const u of [...boundaryUniforms(two), rng.next()])
        cases.push(['draw2', two, u, softmaxDraw2(two[0], two[1], u), exactIndex(two, u)]);
      const five = [...v, v[0] - 1, v[1] + 0.5];
      for (const u of [...boundaryUniforms(five), rng.next()])
        cases.push(['draw5', five, u, softmaxDraw(Float64Array.from(five), 5, u), exactIndex(five, u)]);
    }
    expect(cases.length).toBeGreaterThan(60_000);
    expect(mismatches(cases)).toEqual([]);
  });
});

/**
 * The samplers draw a two-way row as a three-way one whose third logit is -Infinity (weight exactly 0):
 * that must give softmaxDraw2's index, and the exact categorical draw's, for every uniform, including
 * those on and next to the boundary and rows whose second weight underflows.
 */
import { describe, expect, it } from 'vitest';
import { categoricalIndex, Rng } from '../../src/core/prng.ts';
import { softmaxDraw2, softmaxDraw3 } from '../../src/models/softmax-draw.ts';

describe('a two-way row as a three-way row with a -Infinity logit', () => {
  it('draws softmaxDraw2 and the exact index', () => {
    const rng = new Rng(11);
    const rows: [number, number][] = [
      [0, 0],
      [0, -800],
      [-745.3, 0],
      [3, 3 - 1e-12],
    ];
    for (let i = 0; i < 2000; i++) {
      const s = [0.1, 1, 5, 40][i % 4];
      rows.push([rng.normal(0, s), rng.normal(0, s)]);
    }
    for (const [v0, v1] of rows) {
      const mx = Math.max(v0, v1);
      const w = [v0 - mx === 0 ? 1 : Math.exp(v0 - mx), v1 - mx === 0 ? 1 : Math.exp(v1 - mx)];
      const edge = w[0] / (w[0] + w[1]);
      const us = [0, 1 - 2 ** -53, rng.next(), rng.next()];
      for (let k = -3; k <= 3; k++) us.push(Math.min(1 - 2 ** -53, Math.max(0, edge + k * 2 ** -53)));
      for (const u of us) {
        const exact = categoricalIndex(u, w);
        expect(softmaxDraw3(v0, v1, Number.NEGATIVE_INFINITY, u), `${v0} ${v1} u=${u}`).toBe(exact);
        expect(softmaxDraw2(v0, v1, u)).toBe(exact);
      }
    }
  });
});

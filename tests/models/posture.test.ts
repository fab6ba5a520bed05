import { describe, expect, it } from 'vitest';
import { movingAverage, splitPosture } from '../../src/models/posture.ts';

describe('posture / shake split', () => {
  it('keeps constants, sums back exactly, and removes a slow drift from a fast shake', () => {
    expect(Array.from(movingAverage([2, 2, 2, 2, 2], 3))).toEqual([2, 2, 2, 2, 2]);
    const n = 1000;
    const y = Float64Array.from({ length: n }, (_, t) => 0.01 * t + Math.sin((2 * Math.PI * 3 * t) / 125));
    const { posture, shake } = splitPosture(y);
    for (let t = 0; t < n; t++) expect(Math.abs(posture[t] + shake[t] - y[t])).toBeLessThan(1e-12);
    // Away from the edges the double 0.8 s boxcar keeps the linear drift and passes the 3 Hz shake to `shake`.
    let err = 0;
    for (let t = 100; t < n - 100; t++) err = Math.max(err, Math.abs(posture[t] - 0.01 * t));
    expect(err).toBeLessThan(0.05);
    let amp = 0;
    for (let t = 100; t < n - 100; t++) amp = Math.max(amp, Math.abs(shake[t]));
    expect(amp).toBeGreaterThan(0.95);
  });
});

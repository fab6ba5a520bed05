import { describe, expect, it } from 'vitest';
import { serializeBundle, validateBundle } from '../../src/models/bundle.ts';
import { carriedLogLik, trainCarriedBundle } from '../../src/models/train-carried.ts';
import { syntheticEpisode } from './synthetic-episodes.ts';
import { butterworthLowPass, movingAverage, POSTURE_WINDOW, splitPosture } from '../../src/models/posture.ts';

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

describe('zero-phase Butterworth low-pass', () => {
  const fps = 125;
  const sine = (hz: number, n = 2000) =>
    Float64Array.from({ length: n }, (_, t) => Math.sin((2 * Math.PI * hz * t) / fps));
  /** Forward and backward: the amplitude gain is |H|^2 of the bilinear 4th-order Butterworth. */
  const gain = (hz: number, cutoff: number) => {
    const r = Math.tan((Math.PI * hz) / fps) / Math.tan((Math.PI * cutoff) / fps);
    return 1 / (1 + r ** 8);
  };

  it('passes each frequency with the Butterworth gain squared and no delay', () => {
    for (const hz of [0.3, 1, 1.8, 2.2, 2.6, 3.3, 4.6]) {
      const y = butterworthLowPass(sine(hz), 2.2, fps);
      // Away from the ends, the least-squares fit a sin + b cos: a is the gain, b the phase's trace.
      let ss = 0;
      let cc = 0;
      let sc = 0;
      let ys = 0;
      let yc = 0;
      for (let t = 500; t < 1500; t++) {
        const si = Math.sin((2 * Math.PI * hz * t) / fps);
        const co = Math.cos((2 * Math.PI * hz * t) / fps);
        ss += si * si;
        cc += co * co;
        sc += si * co;
        ys += y[t] * si;
        yc += y[t] * co;
      }
      const det = ss * cc - sc * sc;
      const a = (ys * cc - yc * sc) / det;
      const b = (yc * ss - ys * sc) / det;
      expect(a, `${hz} Hz`).toBeCloseTo(gain(hz, 2.2), 3);
      expect(Math.abs(b), `${hz} Hz quadrature`).toBeLessThan(1e-3);
    }
    // -6 dB at the cutoff, and the laugh pulse (4.6 Hz) left out of the posture almost entirely.
    expect(gain(2.2, 2.2)).toBeCloseTo(0.5, 12);
    expect(gain(4.6, 2.2)).toBeLessThan(0.005);
  });

  it('keeps a constant and a ramp at the ends, and the split sums back', () => {
    expect(
      Array.from(butterworthLowPass([3, 3, 3, 3, 3], 2.2, fps)).every((v) => Math.abs(v - 3) < 1e-12),
    ).toBe(true);
    const y = Float64Array.from(
      { length: 600 },
      (_, t) => 0.02 * t + 0.5 * Math.sin((2 * Math.PI * 4.6 * t) / fps),
    );
    const { posture, shake } = splitPosture(y, { window: POSTURE_WINDOW, lowPassHz: 2.2, fps });
    for (let t = 0; t < y.length; t++) expect(posture[t] + shake[t]).toBeCloseTo(y[t], 12);
    for (const t of [150, 300, 450]) expect(Math.abs(posture[t] - 0.02 * t)).toBeLessThan(0.01);
    // The odd reflection keeps the ends near the ramp (within 0.2 deg, under half the 0.5 deg shake).
    for (const t of [0, 5, 594, 599]) expect(Math.abs(posture[t] - 0.02 * t)).toBeLessThan(0.2);
    expect(butterworthLowPass([], 2, fps)).toHaveLength(0);
    expect(Array.from(butterworthLowPass([7], 2, fps))).toEqual([7]);
  });

  it('leaves the lean in the posture where the moving average lets it into the shake', () => {
    // A 12 deg lean building up over 0.4 s, held 1 s, with a 4.6 Hz shake of 1 deg on top.
    const n = 500;
    const lean = Float64Array.from(
      { length: n },
      (_, t) => 12 / (1 + Math.exp(-(t - 200) / 10)) - 12 / (1 + Math.exp(-(t - 330) / 10)),
    );
    const y = Float64Array.from(lean, (v, t) => v + Math.sin((2 * Math.PI * 4.6 * t) / fps));
    const rmsDiff = (a: Float64Array) =>
      Math.sqrt(a.reduce((s, v, t) => s + (v - (y[t] - lean[t])) ** 2, 0) / n);
    const butter = splitPosture(y, { window: POSTURE_WINDOW, lowPassHz: 2.2, fps }).shake;
    const boxes = splitPosture(y).shake;
    expect(rmsDiff(butter)).toBeLessThan(0.3);
    expect(rmsDiff(boxes)).toBeGreaterThan(5 * rmsDiff(butter));
  });
});

it('carried training with a Butterworth split records it, and the bundle check bounds the cutoff', () => {
  const eps = [syntheticEpisode(340, 8), syntheticEpisode(341, 8)];
  const train = (postureLowPassHz?: number) =>
    trainCarriedBundle(
      eps.map((e) => e.episode),
      eps.map((e) => e.features),
      { seed: 1, quick: true, skipCoupled: true, postureLowPassHz },
      { trainingSubjects: ['synthetic'] },
    ).bundle;
  const split = train(2.2);
  expect(split.postureSplit).toEqual({ lowPassHz: 2.2 });
  expect(train().postureSplit).toBeUndefined();
  const text = serializeBundle(split);
  expect(validateBundle(JSON.parse(text)).postureSplit?.lowPassHz).toBe(2.2);
  const bad = JSON.parse(text);
  bad.postureSplit.lowPassHz = 80;
  expect(() => validateBundle(bad, 'b.json')).toThrow(
    /b\.json.*postureSplit\.lowPassHz.*cutoff in \(0, 62\.5\)/,
  );
  // The held-out likelihood splits the episodes as the training did: the same value for the same data.
  const ll = carriedLogLik(split, [eps[0].episode], [eps[0].features]);
  expect(Number.isFinite(ll.tplhmm)).toBe(true);
  const other = carriedLogLik({ ...split, postureSplit: undefined }, [eps[0].episode], [eps[0].features]);
  expect(other.tplhmm).not.toBe(ll.tplhmm);
}, 60_000);

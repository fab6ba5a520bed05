import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import {
  fitStreamLhmm,
  INTERVAL_SD_FACTOR,
  lhmmFromTemplate,
  lhmmLogLik,
} from '../../src/models/loop-hmm.ts';
import { sineTemplate } from '../../src/models/emission-templates.ts';

/**
 * Phone-length pieces (10-40 frames at 125 fps) of a 2 Hz shake whose amplitude varies from piece to
 * piece (0.3-1.2 deg) plus 0.04 deg sensor noise, like the pooled corpus segments. The simulated held-out
 * subject s3 moves ~1.6x more than s1/s2 (shake sd 0.74-0.93 vs 0.46-0.57 deg), so 6-20 % of its frames
 * fall outside the training range: that is where the wider Gaussians pay off.
 */
function pieces(n: number, rng: Rng, gain = 1): Float64Array[] {
  return Array.from({ length: n }, () => {
    const T = 10 + rng.int(31);
    const amp = gain * rng.uniform(0.3, 1.2);
    const phase = rng.uniform(0, 2 * Math.PI);
    return Float64Array.from(
      { length: T },
      (_, t) => amp * Math.sin(phase + (2 * Math.PI * 2 * t) / 125) + rng.normal(0, 0.04),
    );
  });
}

describe('interval Gaussian width', () => {
  it('defaults to 0.75 of the interval width', () => {
    const p = lhmmFromTemplate(sineTemplate(8, 5), -1, 1);
    for (const sd of p.sds) expect(sd).toBeCloseTo(INTERVAL_SD_FACTOR * (2 / 5), 12);
    expect(lhmmFromTemplate(sineTemplate(8, 5), -1, 1, 0.5).sds[0]).toBeCloseTo(0.2, 12);
  });

  it('trades a little same-subject fit for a much better fit of a subject who moves 1.6x more', () => {
    const rng = new Rng(7);
    const train = pieces(150, rng);
    const same = pieces(80, rng);
    const larger = pieces(80, rng, 1.6);
    const opts = { maxIter: 20, screenIter: 5 };
    const wide = fitStreamLhmm(train, undefined, opts);
    const narrow = fitStreamLhmm(train, undefined, { ...opts, sdFactor: 0.5 });
    const perFrame = (p: typeof wide.params, test: Float64Array[]) =>
      lhmmLogLik(p, test) / test.reduce((a, y) => a + y.length, 0);
    // Same subject: half-width Gaussians fit better (by < 0.2 nats/frame here).
    expect(perFrame(narrow.params, same)).toBeGreaterThan(perFrame(wide.params, same));
    expect(perFrame(narrow.params, same) - perFrame(wide.params, same)).toBeLessThan(0.2);
    // Larger-amplitude subject: the default width wins by more than it lost.
    const gain = perFrame(wide.params, larger) - perFrame(narrow.params, larger);
    expect(gain).toBeGreaterThan(perFrame(narrow.params, same) - perFrame(wide.params, same));
  });
});

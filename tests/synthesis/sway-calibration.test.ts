import { describe, expect, it } from 'vitest';
import { N_STREAMS } from '../../src/core/streams.ts';
import { parseBundle, serializeBundle } from '../../src/models/bundle.ts';
import { trainCarriedCorpus } from '../../src/models/node/train-pipeline.ts';
import { trainCarriedBundle } from '../../src/models/train-carried.ts';
import {
  pooledGains,
  postureBandVariances,
  SWAY_KINDS,
  scaledSway,
  swayCalibration,
  withSwayCalibration,
} from '../../src/synthesis/sway-calibration.ts';
import { smallBundle } from '../models/bundle-fixture.ts';
import { syntheticEpisode } from '../models/synthetic-episodes.ts';

const eps = [
  syntheticEpisode(520, 6),
  syntheticEpisode(521, 5),
  syntheticEpisode(522, 6, 's2'),
  syntheticEpisode(523, 5, 's2'),
];
const episodes = eps.map((e) => e.episode);
const features = eps.map((e) => e.features);
const prov = { trainingSubjects: ['s1', 's2'], date: '2026-01-01T00:00:00.000Z' };
const trained = () =>
  parseBundle(
    serializeBundle(trainCarriedBundle(episodes, features, { seed: 3, quick: true }, prov).bundle),
    'trained',
  );

/** got[i] is want[i] x gain, to `digits` decimals. */
function expectScaled(got: readonly number[], want: readonly number[], gain: number, digits: number): void {
  expect(got).toHaveLength(want.length);
  for (const [i, w] of want.entries()) expect(got[i]).toBeCloseTo(w * gain, digits);
}

/** log(real / synthesized) of the posture band's variance over the training frames, per stream. */
function logMismatch(b: ReturnType<typeof trained>, kind: string): number[] {
  return pooledGains(postureBandVariances(b, episodes, features, [kind], 3).get(kind)!).map(
    (g) => 2 * Math.log(g),
  );
}

describe('sway calibration', () => {
  it('pooled gains: sqrt of the frame-weighted ratio, 1 where a variance is 0', () => {
    const per = new Map([
      ['a', { frames: 300, real: [4, 1, 0, 2, 2, 0], synth: [1, 1, 1, 2, 2, 0] }],
      ['b', { frames: 100, real: [0, 5, 1, 2, 2, 0], synth: [1, 1, 1, 2, 0, 0] }],
    ]);
    const g = pooledGains(per);
    expect(g[0]).toBeCloseTo(Math.sqrt(1200 / 400), 12);
    expect(g[1]).toBeCloseTo(Math.sqrt(800 / 400), 12);
    expect(g[2]).toBeCloseTo(Math.sqrt(100 / 400), 12);
    expect(g[3]).toBe(1);
    expect(g[4]).toBeCloseTo(Math.sqrt(800 / 600), 12);
    expect(g[5]).toBe(1);
  });

  it('brings the synthesized posture band to the training subjects’ size; scales only the sway chains', () => {
    const before = trained();
    const cal = swayCalibration(before, episodes, features, 3);
    expect(cal).not.toBeNull();
    expect(cal!.subjects).toEqual(['s1', 's2']);
    const copy = serializeBundle(before);
    const after = withSwayCalibration(before, cal!);
    expect(serializeBundle(before)).toBe(copy);
    for (const kind of SWAY_KINDS) {
      const was = logMismatch(before, kind);
      const now = logMismatch(after, kind);
      // The sway's curve is linear in its emissions: one step lands on the target.
      expect(Math.max(...was.map(Math.abs))).toBeGreaterThan(0.1);
      for (let c = 0; c < N_STREAMS; c++) expect(Math.abs(now[c])).toBeLessThan(1e-9);
    }
    for (const [key, g] of Object.entries(after.generators)) {
      if (!g.sway) continue;
      const o = before.generators[key];
      for (const kind of SWAY_KINDS)
        for (const [c, ch] of g.sway[kind].chains.entries()) {
          const gain = cal!.gains[kind][c];
          expectScaled(ch.means, o.sway![kind].chains[c].means, gain, 12);
          expectScaled(ch.sds, o.sway![kind].chains[c].sds, gain, 12);
        }
      expect(g.lhmm!.chains[0].means).toEqual(o.lhmm!.chains[0].means);
    }
    // Written and read again, the record is kept.
    const back = parseBundle(serializeBundle(after), 'calibrated');
    expect(back.provenance.swayCalibration?.gains.lhmm).toHaveLength(N_STREAMS);
  }, 120_000);

  it('scales a chains array shared by several entries once', () => {
    const b = trained();
    const keys = Object.keys(b.generators).filter((k) => b.generators[k].sway);
    b.generators[keys[1]].sway = b.generators[keys[0]].sway;
    const m0 = b.generators[keys[0]].sway!.lhmm.chains[0].means[0];
    const gains = { lhmm: Array(N_STREAMS).fill(2), tplhmm: Array(N_STREAMS).fill(2) };
    const s = scaledSway(b, gains);
    expect(s.generators[keys[0]].sway!.lhmm.chains).toBe(s.generators[keys[1]].sway!.lhmm.chains);
    expect(s.generators[keys[1]].sway!.lhmm.chains[0].means[0]).toBeCloseTo(2 * m0, 12);
    expect(b.generators[keys[1]].sway!.lhmm.chains[0].means[0]).toBe(m0);
  }, 120_000);

  it('is null for a bundle without sway chains (the paper-exact restart bundles)', () => {
    expect(swayCalibration(smallBundle(), episodes, features, 1)).toBeNull();
  });
});

describe('the training pipeline calibrates the sway chains', () => {
  const corpusDir = new URL('../fixtures/handmade-corpus', import.meta.url).pathname;
  const run = (swayCalibration: boolean) =>
    trainCarriedCorpus({
      corpusDir,
      trainSubjects: ['s01', 's02'],
      evalSubjects: [],
      seed: 2,
      quick: true,
      workers: 1,
      swayCalibration,
    });

  it('by default, and records the gains; --no-sway-calibration keeps the fitted chains', async () => {
    const [on, off] = [await run(true), await run(false)];
    const cal = on.bundle.provenance.swayCalibration;
    expect(cal?.subjects).toEqual(['s01', 's02']);
    expect(off.bundle.provenance.swayCalibration).toBeUndefined();
    const key = Object.keys(off.bundle.generators).find((k) => off.bundle.generators[k].sway)!;
    const a = parseBundle(on.text, 'on').generators[key];
    const b = parseBundle(off.text, 'off').generators[key];
    for (const kind of SWAY_KINDS)
      for (const [c, ch] of b.sway![kind].chains.entries())
        expectScaled(a.sway![kind].chains[c].means, ch.means, cal!.gains[kind][c], 4);
    expect(a.tplhmm).toEqual(b.tplhmm);
  }, 300_000);
});

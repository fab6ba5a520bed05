import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import { N_STREAMS } from '../../src/core/streams.ts';
import { serializeBundle, validateBundle } from '../../src/models/bundle.ts';
import { trainSwitchingCoupling } from '../../src/models/coupled/switching-coupling.ts';
import { U_LIMIT } from '../../src/models/coupled/structure.ts';
import { sineTemplate } from '../../src/models/emission-templates.ts';
import { compileTopology } from '../../src/models/forward-backward.ts';
import { intervalGaussians } from '../../src/models/gaussian.ts';
import { loopSuccessors } from '../../src/models/loop-topology.ts';
import {
  lhmmOfGroup,
  type SwitchingSequence,
  switchingLogLik,
  tplhmmOfGroup,
  trainSwitchingLhmm,
  trainSwitchingTplhmm,
} from '../../src/models/switching-chains.ts';
import { trainCarriedBundle } from '../../src/models/train-carried.ts';
import { synthesizeDetailed } from '../../src/synthesis/synthesize.ts';
import { syntheticEpisode } from './synthetic-episodes.ts';

const TEMPLATE = sineTemplate(8, 5);

/**
 * Sequences from a known switching loop chain: group 0 moves on with probability 0.5 per frame, group 1
 * with 0.08; the groups alternate in blocks and the state is carried across the switch.
 */
function switchingData(seed: number, nSeq: number, T: number): SwitchingSequence[] {
  const rng = new Rng(seed);
  const g = intervalGaussians(-2, 2, TEMPLATE.nIntervals);
  const means = TEMPLATE.assign.map((k) => g.means[k]);
  const N = TEMPLATE.nStates;
  const next = [0.5, 0.08];
  return Array.from({ length: nSeq }, () => {
    const group = new Int32Array(T);
    const y = new Float64Array(T);
    let s = rng.int(N);
    let block = 0;
    for (let t = 0; t < T; t++) {
      if (t % 15 === 0) block = rng.int(2);
      group[t] = block;
      if (t > 0 && rng.next() < next[group[t]]) s = (s + 1) % N;
      y[t] = means[s] + rng.normal(0, 0.15);
    }
    // phi_t = [1, 0]: the bias only.
    const phi = new Float64Array(T * 2);
    for (let t = 0; t < T; t++) phi[2 * t] = 1;
    return { y, group, phi };
  });
}

describe('switching loop chains (state carried across generators)', () => {
  const seqs = switchingData(7, 12, 400);

  it('tied Baum-Welch never lowers the likelihood, rows stay on the loop topology', () => {
    const fit = trainSwitchingLhmm(TEMPLATE, seqs, 2, { maxIter: 25 }, true);
    for (let k = 1; k < fit.history.length; k++)
      expect(fit.history[k]).toBeGreaterThanOrEqual(fit.history[k - 1] - 1e-9 * Math.abs(fit.history[k - 1]));
    const topo = compileTopology(fit.chain.succ);
    expect(fit.chain.succ).toEqual(loopSuccessors(8));
    for (const rows of fit.rows)
      for (let i = 0; i < topo.nStates; i++) {
        let sum = 0;
        for (let e = topo.rowStart[i]; e < topo.rowStart[i + 1]; e++) sum += rows[e];
        expect(sum).toBeCloseTo(1, 12);
      }
  });

  it("learns each generator's gain on the shared emissions: a group whose motion is 3x larger gets a 3x gain", () => {
    const scaled = seqs.map((s) => ({
      ...s,
      y: Float64Array.from(s.y, (v, t) => (s.group[t] === 1 ? 3 * v : v)),
    }));
    const fit = trainSwitchingLhmm(TEMPLATE, scaled, 2, { maxIter: 30, gainPrior: 0 });
    expect(fit.gains[1] / fit.gains[0]).toBeGreaterThan(2.7);
    expect(fit.gains[1] / fit.gains[0]).toBeLessThan(3.3);
    for (let k = 1; k < fit.history.length; k++)
      expect(fit.history[k]).toBeGreaterThanOrEqual(fit.history[k - 1] - 1e-9 * Math.abs(fit.history[k - 1]));
    // The exported per-group chains carry the gain, and their likelihood is the trained one.
    const chains = [0, 1].map((g) => lhmmOfGroup(fit, g));
    expect(chains[1].means[2] / chains[0].means[2]).toBeCloseTo(fit.gains[1] / fit.gains[0], 12);
    const fixed = trainSwitchingLhmm(TEMPLATE, scaled, 2, { maxIter: 30, gains: false });
    expect(fixed.gains).toEqual([1, 1]);
    expect(switchingLogLik(chains, null, scaled)).toBeGreaterThan(
      switchingLogLik(
        [0, 1].map((g) => lhmmOfGroup(fixed, g)),
        null,
        scaled,
      ),
    );
  });

  it('recovers which generator runs the loop fast and which holds it', () => {
    const fit = trainSwitchingLhmm(TEMPLATE, seqs, 2, { maxIter: 60, priorStrength: 1 });
    const topo = compileTopology(fit.chain.succ);
    const nextOf = (g: number) =>
      Array.from({ length: topo.nStates }, (_, i) => fit.rows[g][topo.rowStart[i] + 1]);
    const fast = nextOf(0);
    const slow = nextOf(1);
    const mean = (v: number[]) => v.reduce((a, b) => a + b, 0) / v.length;
    expect(mean(fast)).toBeGreaterThan(0.35);
    expect(mean(fast)).toBeLessThan(0.65);
    expect(mean(slow)).toBeGreaterThan(0.03);
    expect(mean(slow)).toBeLessThan(0.15);
    // The exact whole-sequence likelihood of the returned chains is the fit's own.
    const ll = switchingLogLik([lhmmOfGroup(fit, 0), lhmmOfGroup(fit, 1)], null, seqs);
    expect(ll).toBeCloseTo(fit.logLik, 6);
  });

  it('the TPLHMM starts exactly at the LHMM (W = [log a, 0]) and GEM does not lower its objective', () => {
    const lh = trainSwitchingLhmm(TEMPLATE, seqs, 2, { maxIter: 15 });
    const tp = trainSwitchingTplhmm(lh, seqs, 2, { maxIter: 4 });
    const llLhmm = switchingLogLik([lhmmOfGroup(lh, 0), lhmmOfGroup(lh, 1)], null, seqs);
    expect(tp.history[0]).toBeCloseTo(llLhmm, 6);
    const ll = switchingLogLik(
      [lhmmOfGroup(lh, 0), lhmmOfGroup(lh, 1)],
      [tplhmmOfGroup(lh, tp, 0), tplhmmOfGroup(lh, tp, 1)],
      seqs,
    );
    expect(ll).toBeGreaterThanOrEqual(tp.history[0] - 1e-6);
  });

  it('learns a bounded shared coupling that explains a follower chain better than none', () => {
    // Stream 1 copies stream 0 one frame later; the other streams are independent.
    const data = switchingData(11, 6, 300);
    const follower = data.map((s) => {
      const y = new Float64Array(s.y.length);
      for (let t = 1; t < y.length; t++) y[t] = s.y[t - 1];
      return y;
    });
    const lh = trainSwitchingLhmm(TEMPLATE, data, 2, { maxIter: 10 });
    const tp = trainSwitchingTplhmm(lh, data, 2, { maxIter: 2 });
    const chains = [0, 1].map((g) => Array.from({ length: N_STREAMS }, () => tplhmmOfGroup(lh, tp, g)));
    const seqs = data.map((s, r) => ({
      obs: Array.from({ length: N_STREAMS }, (_, c) =>
        c === 1 ? follower[r] : c === 0 ? s.y : data[(r + c) % 6].y,
      ),
      group: s.group,
      phi: s.phi as Float64Array,
    }));
    const { U, history } = trainSwitchingCoupling(chains, seqs, { iterations: 3, seed: 2 });
    expect(history[history.length - 1]).toBeLessThan(history[0]);
    let max01 = 0;
    for (const row of U[1][0]) for (const v of row) max01 = Math.max(max01, Math.abs(v));
    let max23 = 0;
    for (const row of U[2][3]) for (const v of row) max23 = Math.max(max23, Math.abs(v));
    expect(max01).toBeGreaterThan(max23);
    for (const a of U)
      for (const b of a)
        for (const row of b) for (const v of row) expect(Math.abs(v)).toBeLessThanOrEqual(U_LIMIT);
  });
});

describe('carried synthesis', () => {
  const eps = [syntheticEpisode(320, 10), syntheticEpisode(321, 10)];
  const { bundle } = trainCarriedBundle(
    eps.map((e) => e.episode),
    eps.map((e) => e.features),
    { seed: 1, quick: true },
    { trainingSubjects: ['synthetic'] },
  );
  const { episode, features } = syntheticEpisode(322, 8);

  it('refuses a carried bundle whose generators do not share the chains (or the sway chains)', () => {
    const text = serializeBundle(bundle);
    const other = JSON.parse(text);
    const ch = other.generators['a:high'].tplhmm.chains[2];
    ch.nStates = 4;
    ch.succ = loopSuccessors(4);
    ch.means = ch.means.slice(0, 4);
    ch.sds = ch.sds.slice(0, 4);
    ch.pi = [0.25, 0.25, 0.25, 0.25];
    ch.W = ch.W.slice(0, 4).map((row: number[][], i: number) => row.slice(0, ch.succ[i].length));
    expect(() => validateBundle(other, 'b.json')).toThrow(
      /generators\["a:high"\]\.tplhmm\.chains\[2\]\.succ/,
    );
    const noSway = JSON.parse(text);
    noSway.generators['e:high'].sway = null;
    expect(() => validateBundle(noSway, 'b.json')).toThrow(/generators\["e:high"\]\.sway/);
    expect(validateBundle(JSON.parse(text)).chainState).toBe('carried');
  });

  it('never jumps at a phone boundary: every frame is a topology move of the previous state', () => {
    expect(bundle.chainState).toBe('carried');
    for (const model of ['lhmm', 'tplhmm', 'ctplhmm'] as const) {
      const d = synthesizeDetailed(bundle, { phones: episode.phones, features }, { model, seed: 4 });
      expect(d.segments.length).toBeGreaterThan(5);
      for (let c = 0; c < N_STREAMS; c++) {
        const succ = bundle.generators.sil.lhmm!.chains[c].succ;
        for (let t = 1; t < d.states[c].length; t++)
          expect(succ[d.states[c][t - 1]]).toContain(d.states[c][t]);
      }
    }
  });
});

import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import { FPS, N_STREAMS } from '../../src/core/streams.ts';
import type { AudioFeatures, Episode, Motion, PhoneSegment } from '../../src/core/types.ts';
import { evaluate, type ModelAccess, type ModelName } from '../../src/evaluation/evaluate.ts';
import { evaluationFigureSpec } from '../../src/evaluation/report-figure.ts';
import { formatReport } from '../../src/evaluation/report-text.ts';
import { realizations } from '../../src/evaluation/table1.ts';
import type { LhmmParams } from '../../src/models/model-types.ts';

/** A small in-memory test subject: bouts of 'fricative'/'a' pulses at ~4.5 Hz moving the torso. */
function makeEpisode(i: number): { ep: Episode; feats: AudioFeatures } {
  const rng = new Rng(100 + i);
  const dur = 3 + rng.uniform(0, 1.5);
  const n = Math.round(dur * FPS);
  const phones: PhoneSegment[] = [];
  let t = 0;
  phones.push({ label: 'sil', intensity: null, start: 0, end: 0.4 });
  t = 0.4;
  while (t < dur - 0.5) {
    const h = rng.uniform(0.06, 0.1);
    const v = rng.uniform(0.1, 0.16);
    const intensity = rng.next() < 0.5 ? 'low' : 'high';
    phones.push({ label: 'fricative', intensity, start: t, end: t + h });
    phones.push({ label: 'a', intensity, start: t + h, end: t + h + v });
    t += h + v;
  }
  phones.push({ label: 'sil', intensity: null, start: t, end: dur });
  const f0 = 4 + rng.uniform(0, 1);
  const streams = Array.from({ length: N_STREAMS }, (_, c) => {
    const amp = [2, 1, 0.8, 4, 1.5, 1][c];
    const ph = rng.uniform(0, 6.28);
    return Float64Array.from(
      { length: n },
      (_, k) => amp * Math.sin((2 * Math.PI * f0 * k) / FPS + ph) + rng.normal(0, 0.3),
    );
  });
  const energyDb = Float64Array.from(
    { length: n },
    (_, k) => 60 + 10 * Math.sin((2 * Math.PI * f0 * k) / FPS),
  );
  const pitchHz = Float64Array.from({ length: n }, (_, k) => (energyDb[k] > 62 ? 220 : 0));
  const ep: Episode = {
    subject: 'S3',
    id: `ep${i}`,
    audio: { sampleRate: 8000, channels: [new Float32Array(Math.round(dur * 8000))] },
    phones,
    motion: { fps: FPS, streams },
  };
  return { ep, feats: { fps: FPS, pitchHz, energyDb } };
}

function loopLhmm(lo: number, hi: number): LhmmParams {
  const N = 4;
  const means = [0.5, 1, 0.5, 0].map((u) => lo + u * (hi - lo));
  return {
    nStates: N,
    succ: [
      [0, 1, 3],
      [1, 2, 0],
      [2, 3, 1],
      [3, 0, 2],
    ],
    means,
    sds: means.map(() => (hi - lo) / 4),
    pi: [0.25, 0.25, 0.25, 0.25],
    A: Array.from({ length: N }, () => [0.7, 0.28, 0.02]),
  };
}

function fakeAccess(episodes: Episode[], perfect: ModelName | null): ModelAccess {
  return {
    synthesize(ep, _f, model, seed) {
      const n = ep.motion.streams[0].length;
      if (model === perfect) return ep.motion;
      // Models differ by frequency offset; the seed changes the phase and noise.
      const rng = new Rng(seed).fork(`${model}:${ep.id}`);
      const f = ({ lhmm: 3, tplhmm: 4.2, ctplhmm: 4.4 } as Record<string, number>)[model];
      const m: Motion = {
        fps: FPS,
        streams: Array.from({ length: N_STREAMS }, (_, c) => {
          const ph = rng.uniform(0, 6.28);
          return Float64Array.from(
            { length: n },
            (_, k) => 2 * Math.sin((2 * Math.PI * f * k) / FPS + ph) + (c < 3 ? 0.5 : 1) * rng.normal(0, 0.3),
          );
        }),
      };
      return m;
    },
    lhmm: (_key, c) => {
      void episodes;
      const amp = [2, 1, 0.8, 4, 1.5, 1][c];
      return loopLhmm(-amp, amp);
    },
  };
}

const data = Array.from({ length: 4 }, (_, i) => makeEpisode(i));
const episodes = data.map((d) => d.ep);
const features = data.map((d) => d.feats);
const quick = {
  seeds: [1, 2],
  outputs: ['means'] as ('means' | 'smooth')[],
  ptRules: ['fractional', 'integer'] as const,
  models: ['lhmm', 'tplhmm', 'ctplhmm'] as ('lhmm' | 'tplhmm' | 'ctplhmm')[],
  permutations: 19,
  dependencyMinFrames: 100,
  figureEpisodes: 2,
};

describe('evaluate (in-memory subject and fake models)', () => {
  it('is deterministic for a seed', () => {
    const a = evaluate(episodes, features, fakeAccess(episodes, null), {
      ...quick,
      ptRules: [...quick.ptRules],
    });
    const b = evaluate(episodes, features, fakeAccess(episodes, null), {
      ...quick,
      ptRules: [...quick.ptRules],
    });
    const strip = (r: typeof a) => JSON.stringify({ ...r, timings: null });
    expect(strip(a)).toBe(strip(b));
    expect(a.table1.length).toBe(2);
    expect(a.figures.length).toBe(2);
    // A different seed list changes the synthetic numbers.
    const c = evaluate(episodes, features, fakeAccess(episodes, null), {
      ...quick,
      ptRules: ['fractional'],
      seeds: [7],
    });
    expect(c.table1[0].systems.lhmm!.amplitude.mean).not.toBe(a.table1[0].systems.lhmm!.amplitude.mean);
  });

  it('scores a model that returns the real motion as 0 and ranks by frequency offset', () => {
    const r = evaluate(episodes, features, fakeAccess(episodes, 'ctplhmm'), {
      ...quick,
      ptRules: ['fractional'],
    });
    const t = r.table1[0].systems;
    expect(t.ctplhmm!.frequency.mean).toBe(0);
    expect(t.ctplhmm!.energy.mean).toBe(0);
    const beyond = r.beyond[0].systems;
    expect(beyond.ctplhmm!.lsdMean).toBe(0);
    expect(beyond.ctplhmm!.w1VelocityRelMean).toBe(0);
    // LHMM at 3 Hz is further from the ~4.5 Hz subject than TPLHMM at 4.2 Hz.
    expect(t.lhmm!.frequency.mean).toBeGreaterThan(t.tplhmm!.frequency.mean);
    // The still baseline has no period at all: frequency error 1.
    expect(t.still!.frequency.mean).toBeCloseTo(1, 12);
    // The oscillator at the subject's mean frequency is close in frequency: the table cannot reject it.
    expect(t.oscillator!.frequency.mean).toBeLessThan(0.15);
    const freq = r.discrimination.find((d) => d.metric === 'table1.fractional.frequency')!;
    expect(freq.separates).toBe(false);
    // Streams of the real subject share one frequency but random phases: dependency counts are reported.
    expect(r.dependency!.real.summary.pairs).toBeGreaterThan(0);
    expect(r.counts.realizations).toBeGreaterThan(30);
  });

  it('motion only: no Table 1 or dependency; laugh figures and verdict; a perfect model meets every target', () => {
    const r = evaluate(episodes, features, fakeAccess(episodes, 'ctplhmm'), {
      ...quick,
      ptRules: ['fractional'],
      motionOnly: true,
    });
    expect(r.table1).toEqual([]);
    expect(r.dependency).toBeNull();
    expect(r.laugh).toHaveLength(1);
    const l = r.laugh[0];
    for (let c = 0; c < 6; c++) {
      expect(l.systems.ctplhmm!.sdRatio[c]).toBeCloseTo(1, 12);
      expect(l.systems.ctplhmm!.bandPowerRatio[c]).toBeCloseTo(1, 12);
    }
    expect(l.systems.still!.sdRatio[0]).toBe(0);
    expect(l.real.pulseSync.onsets).toBeGreaterThan(20);
    // The perfect model has the real pulse sync (same shifts for every system).
    expect(l.systems.ctplhmm!.pulseSync.excess).toBe(
      l.real.pulseSync[l.systems.ctplhmm!.pulseSync.polarity].excess,
    );
    const v = r.verdict[0];
    expect(v.models).toEqual(['ctplhmm']);
    expect(v.rows.every((row) => row.meets.ctplhmm === true)).toBe(true);
    const text = formatReport(r, 'measured on the simulated corpus (seed 1)');
    expect(text).toContain('motion only');
    expect(text).toMatch(
      /Done-when verdict \(output "means"; targets for CTPLHMM\) - measured on the simulated corpus/,
    );
    const spec = evaluationFigureSpec(r, { label: 'measured on the simulated corpus (seed 1)' }) as {
      vconcat: { title?: { subtitle?: string } }[];
    };
    for (const panel of spec.vconcat) expect(panel.title?.subtitle).toContain('simulated corpus');
  });

  it('baselines take their pose, frequency and amplitude from the given training episodes', () => {
    const opts = {
      ...quick,
      ptRules: ['fractional'] as const,
      models: ['ctplhmm'] as ModelName[],
      motionOnly: true,
    };
    const oracle = evaluate(episodes, features, fakeAccess(episodes, 'ctplhmm'), {
      ...opts,
      ptRules: ['fractional'],
    });
    // "Training" subjects that move the same way at half the size and 10 degrees further forward.
    const half = episodes.map((ep) => ({
      ...ep,
      subject: 'S1',
      motion: { fps: FPS, streams: ep.motion.streams.map((x) => x.map((v) => 10 + v / 2)) },
    }));
    const trained = evaluate(episodes, features, fakeAccess(episodes, 'ctplhmm'), {
      ...opts,
      ptRules: ['fractional'],
      baselineFrom: { label: 'the training subject S1', episodes: half },
    });
    expect(oracle.baselineSource).toContain('oracle');
    expect(trained.baselineSource).toBe('the training subject S1');
    expect(formatReport(trained, 'x')).toContain('amplitude of the training subject S1');
    const osc = (r: typeof oracle) => r.laugh[0].systems.oscillator!.sdRatio;
    for (let c = 0; c < N_STREAMS; c++) expect(osc(trained)[c] / osc(oracle)[c]).toBeCloseTo(0.5, 1);
    // The models' figures do not depend on the baselines' source.
    expect(trained.laugh[0].systems.ctplhmm).toEqual(oracle.laugh[0].systems.ctplhmm);
    expect(JSON.stringify(trained.settings)).not.toContain('S1');
  });

  it('windows: short realizations get a context window or are skipped, and are counted', () => {
    const ph = episodes[0].phones;
    const n = episodes[0].motion.streams[0].length;
    const ctx = realizations(ph, n, FPS, { policy: 'context', minSeconds: 1 });
    const skip = realizations(ph, n, FPS, { policy: 'skip', minSeconds: 1 });
    expect(ctx.total).toBe(skip.total);
    expect(ctx.extended).toBe(skip.skipped);
    for (const r of ctx.list) {
      expect(r.winEnd - r.winStart).toBeGreaterThanOrEqual(FPS);
      expect(r.winStart).toBeLessThanOrEqual(r.start);
      expect(r.winEnd).toBeGreaterThanOrEqual(Math.min(r.end, n));
    }
  });
});

import { existsSync, readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { extractFeatures } from '../../src/analysis/features.ts';
import { FormatError } from '../../src/core/errors.ts';
import { isVoicedPhone } from '../../src/voice/index.ts';
import { kolmogorovQ, ksTwoSample } from '../../src/evaluation/stats/ks-test.ts';
import { boutStructure, mergeRuns } from '../../src/planner/bouts.ts';
import { fitMixture, selectMixture } from '../../src/planner/duration-mixture.ts';
import { planLaugh } from '../../src/planner/plan-laugh.ts';
import { parsePlannerModel, serializePlannerModel } from '../../src/planner/planner-model.ts';
import { renderLaughAudio } from '../../src/planner/render-laugh-audio.ts';
import { parseSchedule, planSchedule } from '../../src/planner/schedule.ts';
import { Rng } from '../../src/core/prng.ts';
import { trainPlanner } from '../../src/planner/train-planner.ts';
import { tinyPlanner } from './tiny-planner.ts';

const median = (v: number[]) => {
  const s = [...v].sort((a, b) => a - b);
  return s[s.length >> 1];
};

describe('duration mixture', () => {
  it('finds two classes in bimodal log durations and one in unimodal ones', () => {
    const rng = new Rng(3);
    const two = [
      ...Array.from({ length: 300 }, () => rng.normal(Math.log(0.04), 0.2)),
      ...Array.from({ length: 200 }, () => rng.normal(Math.log(0.4), 0.3)),
    ];
    const comps = selectMixture(two);
    expect(comps).toHaveLength(2);
    expect(Math.exp(comps[0].mean)).toBeCloseTo(0.04, 2);
    expect(Math.exp(comps[1].mean)).toBeCloseTo(0.4, 1);
    expect(comps[0].weight).toBeCloseTo(0.6, 1);
    const one = Array.from({ length: 400 }, () => rng.normal(0, 0.3));
    expect(selectMixture(one)).toHaveLength(1);
    expect(fitMixture(one, 1).components[0].sd).toBeCloseTo(0.3, 1);
  });
});

describe('two-sample KS test', () => {
  it('matches the Kolmogorov distribution and known D values', () => {
    expect(kolmogorovQ(1)).toBeCloseTo(0.27, 3);
    expect(kolmogorovQ(1.36)).toBeCloseTo(0.0495, 3);
    const r = ksTwoSample([1, 2, 3, 4, 5], [3, 4, 5, 6, 7, 8]);
    expect(r.d).toBeCloseTo(0.5, 12);
    const rng = new Rng(9);
    const a = Array.from({ length: 400 }, () => rng.normal());
    const b = Array.from({ length: 400 }, () => rng.normal());
    const c = Array.from({ length: 400 }, () => rng.normal(0.5));
    expect(ksTwoSample(a, b).p).toBeGreaterThan(0.05);
    expect(ksTwoSample(a, c).p).toBeLessThan(1e-6);
  });
});

describe('bout structure', () => {
  it('merges runs and splits bouts at silences of at least the threshold', () => {
    const seg = (label: 'sil' | 'a' | 'fricative', start: number, end: number) => ({
      label,
      start,
      end,
      intensity: label === 'sil' ? null : ('low' as const),
    });
    const phones = [
      seg('sil', 0, 0.2),
      seg('fricative', 0.2, 0.3),
      seg('a', 0.3, 0.4),
      seg('sil', 0.4, 0.45),
      seg('a', 0.45, 0.5),
      seg('a', 0.5, 0.55),
      seg('sil', 0.55, 0.9),
      seg('fricative', 0.9, 1.2),
      seg('sil', 1.2, 1.5),
    ];
    expect(mergeRuns(phones)).toHaveLength(8);
    const b = boutStructure(phones, 0.1);
    expect(b.bouts.map((x) => [x.start, x.end])).toEqual([
      [0.2, 0.55],
      [0.9, 1.2],
    ]);
    expect(b.innerSilences.map((x) => Number(x.toFixed(6)))).toEqual([0.05, 0.35]);
  });
});

describe('laugh planner', () => {
  it('trains a model that survives its own file format', { timeout: 60_000 }, () => {
    const { model } = tinyPlanner();
    const again = parsePlannerModel(serializePlannerModel(model), 'tiny.json');
    expect(again.states.length).toBe(model.states.length);
    expect(again.states.some((s) => s.pause && s.label === 'sil')).toBe(true);
    expect(model.pauseThresholdS).toBeGreaterThan(0.02);
    expect(model.pauseThresholdS).toBeLessThan(0.5);
    // Louder levels were trained from louder bouts: the vowels' energy rises with the level.
    const a = model.states.find((s) => s.label === 'a');
    expect(a?.energyDb[2]).toBeGreaterThan(a?.energyDb[0] ?? 0);
    expect(a?.pitchSt[2]).toBeGreaterThan(a?.pitchSt[0] ?? 0);
  });

  it('pools real transcribed laughs into every level of the phone chain at the asked share', () => {
    const { episodes, model } = tinyPlanner();
    // A "real" set made only of h-vowel syllables: pooled at share 0.5, every level's chain moves to it.
    const syllables = (n: number, t0 = 0) =>
      Array.from({ length: n }, (_, i) => [
        { label: 'fricative' as const, intensity: null, start: t0 + 0.2 * i, end: t0 + 0.2 * i + 0.08 },
        { label: 'a' as const, intensity: null, start: t0 + 0.2 * i + 0.08, end: t0 + 0.2 * (i + 1) },
      ]).flat();
    const sequences = [0, 1, 2].map(() => [
      { label: 'sil' as const, intensity: null, start: 0, end: 0.3 },
      ...syllables(12, 0.3),
      { label: 'sil' as const, intensity: null, start: 2.7, end: 3 },
    ]);
    const options = { levels: 3, minClassCount: 15, source: 'tiny simulated' };
    const pooled = trainPlanner(episodes, {
      ...options,
      real: { sequences, share: 0.5, source: 'syllables' },
    });
    expect(pooled.training.real).toEqual({ source: 'syllables', laughs: 3, transitions: 69, share: 0.5 });
    expect(trainPlanner(episodes, { ...options, real: { sequences, share: 0, source: 'x' } })).toEqual(model);
    const aShare = (m: typeof model, u: number) => {
      let a = 0;
      let all = 0;
      for (let seed = 1; seed <= 30; seed++)
        for (const r of mergeRuns(planLaugh(m, { duration: 3, intensity: u, seed }).phones)) {
          all++;
          if (r.label === 'a') a++;
        }
      return a / all;
    };
    for (const u of [1 / 6, 5 / 6]) expect(aShare(pooled, u)).toBeGreaterThan(aShare(model, u) + 0.1);
    parsePlannerModel(serializePlannerModel(pooled), 'pooled.json');
  });

  it('plans a laugh of the asked duration: contiguous phones, contours on the motion grid', () => {
    const { model } = tinyPlanner();
    const plan = planLaugh(model, { duration: 2.5, intensity: 0.8, seed: 4 });
    expect(plan.duration).toBe(2.5);
    expect(plan.phones[0].start).toBe(0);
    expect(plan.phones[plan.phones.length - 1].end).toBe(2.5);
    for (let i = 1; i < plan.phones.length; i++) expect(plan.phones[i].start).toBe(plan.phones[i - 1].end);
    expect(plan.phones.filter((p) => p.label !== 'sil').length).toBeGreaterThan(3);
    expect(plan.features.fps).toBe(125);
    expect(plan.features.pitchHz.length).toBe(Math.round(2.5 * 125));
    expect(plan.features.energyDb.length).toBe(plan.features.pitchHz.length);
    // Pitch only inside voiced phones; silence has no intensity label, the others low or high.
    for (const p of plan.phones) {
      expect(p.label === 'sil' ? p.intensity === null : p.intensity === 'low' || p.intensity === 'high').toBe(
        true,
      );
      if (isVoicedPhone(p.label)) continue;
      for (let k = Math.ceil(p.start * 125); k < Math.floor(p.end * 125); k++)
        expect(plan.features.pitchHz[k]).toBe(0);
    }
  });

  it('is deterministic for a seed and differs across seeds', () => {
    const { model } = tinyPlanner();
    const a = planLaugh(model, { duration: 3, intensity: 0.5, seed: 7 });
    const b = planLaugh(model, { duration: 3, intensity: 0.5, seed: 7 });
    const c = planLaugh(model, { duration: 3, intensity: 0.5, seed: 8 });
    expect(b).toEqual(a);
    expect(c.phones).not.toEqual(a.phones);
  });

  it('gives faster pulses, higher pitch and more energy at higher intensity', () => {
    const { model } = tinyPlanner();
    const measure = (u: number) => {
      const f0: number[] = [];
      const db: number[] = [];
      let nuclei = 0;
      let seconds = 0;
      for (let seed = 1; seed <= 40; seed++) {
        const p = planLaugh(model, { duration: 4, intensity: u, seed });
        for (const ph of p.phones) {
          if (ph.label === 'sil') continue;
          if (isVoicedPhone(ph.label)) nuclei++;
          for (let k = Math.round(ph.start * 125); k < Math.round(ph.end * 125); k++) {
            if (p.features.pitchHz[k] > 0) f0.push(p.features.pitchHz[k]);
            db.push(p.features.energyDb[k]);
          }
        }
        seconds += 4;
      }
      return { f0: median(f0), db: median(db), rate: nuclei / seconds };
    };
    const low = measure(0.1);
    const high = measure(0.9);
    expect(high.f0).toBeGreaterThan(low.f0 * 1.05);
    expect(high.db).toBeGreaterThan(low.db + 3);
    expect(high.rate).toBeGreaterThan(low.rate);
  });

  it('follows an intensity curve and the voice pitch', () => {
    const { model } = tinyPlanner();
    const plan = planLaugh(model, {
      duration: 4,
      intensity: [
        { t: 0, value: 0 },
        { t: 4, value: 1 },
      ],
      seed: 2,
      pitchHz: 400,
    });
    expect(plan.intensity[0]).toBe(0);
    expect(plan.intensity[plan.intensity.length - 1]).toBeCloseTo(1, 2);
    const voiced = [...plan.features.pitchHz].filter((f) => f > 0);
    expect(median(voiced)).toBeGreaterThan(300);
  });

  it('rejects bad options with a FormatError naming the field', () => {
    const { model } = tinyPlanner();
    expect(() => planLaugh(model, { duration: 0.1, intensity: 0.5 })).toThrow(/duration: expected seconds/);
    expect(() => planLaugh(model, { duration: 2, intensity: 1.5 })).toThrow(FormatError);
    expect(() =>
      planLaugh(model, {
        duration: 2,
        intensity: [
          { t: 1, value: 0.5 },
          { t: 0.5, value: 0.2 },
        ],
      }),
    ).toThrow(/intensity\[1\]\.t: expected a time after 1/);
  });
});

describe('planner model file', () => {
  const text = () => serializePlannerModel(tinyPlanner().model);
  it('names the place of a problem', () => {
    const bad = (edit: (m: Record<string, unknown>) => void) => {
      const m = JSON.parse(text());
      edit(m);
      return () => parsePlannerModel(JSON.stringify(m), 'p.json');
    };
    expect(() => parsePlannerModel('{', 'p.json')).toThrow(/p\.json: JSON text: expected valid JSON/);
    expect(bad((m) => (m.version = 9))).toThrow(/p\.json: version/);
    expect(bad((m) => delete m.states)).toThrow(/p\.json: states/);
    expect(
      bad((m) => {
        (m.transitions as number[][][][])[1][0][0][0] += 0.5;
      }),
    ).toThrow(/transitions\[1\]\[0\]\[0\]: expected probabilities summing to 1/);
    expect(
      bad((m) => {
        (m.states as { pHigh: number[] }[])[2].pHigh.pop();
      }),
    ).toThrow(/states\[2\]\.pHigh: expected 3 values/);
    expect(
      bad((m) => {
        (m.states as { label: string }[])[0].label = 'giggle';
      }),
    ).toThrow(/states\[0\]\.label/);
  });

  it.skipIf(!existsSync('models/planner.json'))('ships a valid models/planner.json', () => {
    const m = parsePlannerModel(readFileSync('models/planner.json', 'utf8'), 'models/planner.json');
    expect(m.training.episodes).toBeGreaterThan(100);
  });
});

describe('schedule', () => {
  it('plans several laughs on one timeline with silence between', () => {
    const { model } = tinyPlanner();
    const items = parseSchedule(
      '[{ "at": 0.4, "duration": 1.5, "intensity": 0.8 }, { "at": 3, "duration": 1, "intensity": 0.2 }]',
    );
    const plan = planSchedule(model, items, { seed: 3 });
    expect(plan.duration).toBe(4);
    expect(plan.features.pitchHz.length).toBe(500);
    expect(plan.phones[0]).toMatchObject({ label: 'sil', start: 0 });
    expect(plan.phones[0].end).toBeGreaterThanOrEqual(0.4);
    const between = plan.phones.find((p) => p.start <= 2.2 && p.end >= 2.8);
    expect(between?.label).toBe('sil');
    for (let k = Math.round(1.95 * 125); k < Math.round(3 * 125); k++)
      expect(plan.features.pitchHz[k]).toBe(0);
  });

  it('rejects overlapping or malformed schedules with a FormatError', () => {
    expect(() =>
      parseSchedule(
        '[{ "at": 0, "duration": 2, "intensity": 0.5 }, { "at": 1, "duration": 1, "intensity": 0.5 }]',
        's.json',
      ),
    ).toThrow(/s\.json: \[1\]\.at: expected a start at or after the previous laugh's end/);
    expect(() => parseSchedule('[{ "at": 0, "duration": 2 }]', 's.json')).toThrow(/\[0\]\.intensity/);
    expect(() =>
      parseSchedule('[{ "at": 0, "duration": 2, "intensity": 0.5, "loud": 1 }]', 's.json'),
    ).toThrow(/\[0\]\.loud/);
    expect(() => parseSchedule('{}', 's.json')).toThrow(/s\.json: \(root\)/);
  });
});

describe('renderLaughAudio', () => {
  it('renders the planned pitch and energy, as laughmotion analyses them back', () => {
    const { model } = tinyPlanner();
    const plan = planLaugh(model, { duration: 4, intensity: 0.7, seed: 5 });
    const { audio } = renderLaughAudio(plan);
    expect(audio.sampleRate).toBe(44100);
    expect(audio.channels[0].length).toBe(Math.round(4 * 44100));
    const f = extractFeatures(audio);
    const pitchErr: number[] = [];
    const dbErr: number[] = [];
    for (let k = 0; k < f.pitchHz.length; k++) {
      const a = plan.features.pitchHz[k];
      if (a > 0 && f.pitchHz[k] > 0) pitchErr.push(Math.abs(f.pitchHz[k] / a - 1));
      dbErr.push(Math.abs(f.energyDb[k] - plan.features.energyDb[k]));
    }
    expect(pitchErr.length).toBeGreaterThan(20);
    expect(median(pitchErr)).toBeLessThan(0.03);
    expect(median(dbErr)).toBeLessThan(2);
    const again = renderLaughAudio(plan);
    expect(again.audio.channels[0]).toEqual(audio.channels[0]);
    const high = renderLaughAudio(plan, { voice: 'high', sampleRate: 16000 });
    expect(high.audio.sampleRate).toBe(16000);
    expect(() => renderLaughAudio(plan, { voice: 'giggly' })).toThrow(/default, low, high/);
  });
});

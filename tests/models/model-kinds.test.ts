/**
 * A model kind added from this file alone (no other file knows it): a still-pose "model" whose chains
 * never leave state 0 (shake 0, so the output is the posture). Registered, it is validated as part of a
 * bundle, synthesized, offered by the CLI's --model check, evaluated beside the built-in kinds (Table 1,
 * the pairwise comparisons) and named in the report.
 */
import { readFileSync } from 'node:fs';
import { z } from 'zod';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { extractFeatures } from '../../src/analysis/features.ts';
import { readCorpus } from '../../src/corpus/node/corpus-reader.ts';
import { FormatError } from '../../src/core/errors.ts';
import { N_STREAMS } from '../../src/core/streams.ts';
import { bundleAccess } from '../../src/evaluation/bundle-access.ts';
import { evaluate } from '../../src/evaluation/evaluate.ts';
import { formatReport } from '../../src/evaluation/report-text.ts';
import { type Bundle, parseBundle } from '../../src/models/bundle.ts';
import {
  type ModelKind,
  modelKindIds,
  registerModelKind,
  unregisterModelKind,
} from '../../src/models/kinds/index.ts';
import { synthesizeDetailed } from '../../src/synthesis/synthesize.ts';
import { randomInput } from '../synthesis/inputs.ts';

const stillPose: ModelKind<{ note: string }> = {
  id: 'stillpose',
  label: 'STILL-KIND',
  description: 'still pose (test kind)',
  schema: z.object({ note: z.string() }).nullable().optional(),
  required: false,
  usesContext: false,
  sway: 'lhmm',
  // Generators without the field still have the model: it has no parameters to learn.
  params: (entry) => (entry as { stillpose?: { note: string } }).stillpose ?? { note: 'untrained' },
  compile: () => ({
    means: Array.from({ length: N_STREAMS }, () => new Float64Array(1)),
    sample(_phi, _stride, a, T, _rng, _init, states) {
      for (const s of states) s.fill(0, a, a + T);
    },
  }),
};

const FIXTURE = 'tests/fixtures/golden/bundle.json';
function restartBundle(): Bundle {
  const b = parseBundle(readFileSync(FIXTURE, 'utf8'), FIXTURE);
  b.chainState = 'restart';
  for (const g of Object.values(b.generators)) g.sway = null;
  return b;
}

describe('a model kind registered from a test file', () => {
  beforeAll(() => registerModelKind(stillPose));
  afterAll(() => unregisterModelKind(stillPose.id));

  it('is listed after the built-in kinds and its field is validated in a bundle', () => {
    expect(modelKindIds()).toEqual(['lhmm', 'tplhmm', 'ctplhmm', 'stillpose']);
    const json = JSON.parse(readFileSync(FIXTURE, 'utf8'));
    json.generators.sil.stillpose = { note: 'kept' };
    expect(parseBundle(JSON.stringify(json)).generators.sil.stillpose).toEqual({ note: 'kept' });
    json.generators.sil.stillpose = { note: 3 };
    expect(() => parseBundle(JSON.stringify(json), 'b.json')).toThrow(/generators\["sil"\]\.stillpose\.note/);
  });

  it('synthesizes: no shake, the output is the posture', () => {
    const { phones, features } = randomInput(8, 5);
    const d = synthesizeDetailed(restartBundle(), { phones, features }, { model: 'stillpose', seed: 3 });
    expect(d.segments.every((s) => s.model === 'stillpose')).toBe(true);
    for (let c = 0; c < N_STREAMS; c++) {
      expect(d.means[c].every((v) => v === 0)).toBe(true);
      expect(Array.from(d.streams[c])).toEqual(Array.from(d.posture[c]));
    }
    // The posture still moves between phones; the built-in kinds add a shake on top of it.
    const lhmm = synthesizeDetailed(restartBundle(), { phones, features }, { model: 'lhmm', seed: 3 });
    expect(lhmm.means[0].some((v) => v !== 0)).toBe(true);
  });

  it('is evaluated beside the built-in kinds and named in the report', async () => {
    const c = await readCorpus(new URL('../fixtures/handmade-corpus', import.meta.url).pathname, {
      subjects: ['s01'],
    });
    const feats = c.episodes.map((e) => extractFeatures(e.audio, { fps: e.motion.fps }));
    const r = evaluate(c.episodes, feats, bundleAccess(restartBundle()), {
      seeds: [1],
      models: ['lhmm', 'stillpose'],
      outputs: ['means'],
      ptRules: ['fractional'],
      permutations: 9,
      dependencyMinFrames: 50,
      figureEpisodes: 1,
      verdictModels: ['stillpose'],
      window: { policy: 'context', minSeconds: 0.5 },
    });
    const t = r.table1[0];
    expect(Number.isFinite(t.systems.stillpose!.frequency.mean)).toBe(true);
    expect(Number.isFinite(t.systems.lhmm!.frequency.mean)).toBe(true);
    expect(t.comparisons.some((x) => x.a === 'stillpose' && x.b === 'lhmm')).toBe(true);
    expect(formatReport(r, 'test')).toContain('STILL-KIND');
  });

  it('an unknown kind is refused with the registered ids', () => {
    const { phones } = randomInput(2, 1);
    expect(() => synthesizeDetailed(restartBundle(), { phones }, { model: 'nope', seed: 1 })).toThrow(
      FormatError,
    );
    expect(() => synthesizeDetailed(restartBundle(), { phones }, { model: 'nope', seed: 1 })).toThrow(
      /lhmm \| tplhmm \| ctplhmm \| stillpose/,
    );
  });
});

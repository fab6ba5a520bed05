import { describe, expect, it } from 'vitest';
import { FormatError } from '../../src/core/errors.ts';
import { GENERATOR_KEYS } from '../../src/core/phonemes.ts';
import { parseBundle, serializeBundle, validateBundle } from '../../src/models/bundle.ts';
import { smallBundle } from './bundle-fixture.ts';

function errorOf(fn: () => unknown): FormatError {
  try {
    fn();
  } catch (e) {
    expect(e).toBeInstanceOf(FormatError);
    return e as FormatError;
  }
  throw new Error('expected a FormatError');
}

describe('model bundle', () => {
  const bundle = smallBundle();
  const text = serializeBundle(bundle);

  it('holds all 23 generators with the three model types or a recorded fallback', () => {
    expect(bundle.format).toBe('laughmotion-bundle');
    expect(bundle.version).toBe(2);
    expect(bundle.chainState).toBe('restart');
    expect(Object.keys(bundle.generators).sort()).toEqual([...GENERATOR_KEYS].sort());
    const trained = Object.entries(bundle.generators).filter(([, g]) => !g.fallback);
    expect(trained.length).toBeGreaterThanOrEqual(4);
    for (const [, g] of trained) {
      expect(g.lhmm!.chains).toHaveLength(6);
      expect(g.tplhmm!.chains).toHaveLength(6);
      expect(g.ctplhmm!.chains).toHaveLength(6);
      expect(g.logLik!.tplhmm).toBeGreaterThanOrEqual(g.logLik!.lhmm - 1e-6 * Math.abs(g.logLik!.lhmm));
    }
    // 'o:low' never occurs in the synthetic episodes: it falls back, and says why.
    expect(bundle.generators['o:low'].fallback).not.toBeNull();
    expect(bundle.generators['o:low'].fallback!.reason).toMatch(/0 segments/);
    expect(bundle.provenance.trainingSubjects).toEqual(['s1', 's2']);
    expect(bundle.provenance.corpus.seed).toBe(100);
  });

  it('round-trips: parse(serialize(b)) serializes to the same text', () => {
    const again = parseBundle(text, 'b.json');
    expect(serializeBundle(again)).toBe(text);
    expect(again).toEqual(bundle);
  });

  it('rejects a wrong type with the JSON path of the value', () => {
    const json = JSON.parse(text);
    const key = Object.keys(json.generators).find((k) => k.includes(':') && !json.generators[k].fallback)!;
    json.generators[key].tplhmm.chains[2].W[3][1][0] = 'x';
    const e = errorOf(() => validateBundle(json, 'm.json'));
    expect(e.message).toBe(
      `m.json: generators["${key}"].tplhmm.chains[2].W[3][1][0]: expected number, found string`,
    );
  });

  it('rejects inconsistent shapes, bad distributions and missing generators with their path', () => {
    const json = JSON.parse(text);
    json.generators.sil.lhmm.chains[1].A[0].push(0.5);
    expect(errorOf(() => validateBundle(json, 'm.json')).message).toMatch(
      /^m\.json: generators\["sil"\]\.lhmm\.chains\[1\]\.A\[0\]: expected \d entries/,
    );
    const j2 = JSON.parse(text);
    j2.generators.sil.ctplhmm.chains[0].pi[0] += 0.5;
    expect(errorOf(() => validateBundle(j2)).where).toBe('generators["sil"].ctplhmm.chains[0].pi');
    const j3 = JSON.parse(text);
    delete j3.generators['a:low'];
    expect(errorOf(() => validateBundle(j3)).where).toBe('generators["a:low"]');
    const j4 = JSON.parse(text);
    j4.generators.sil.tplhmm.chains[0].sds[0] = -1;
    expect(errorOf(() => validateBundle(j4)).where).toBe('generators["sil"].tplhmm.chains[0].sds[0]');
  });

  it('rejects newer versions, other formats and non-JSON', () => {
    const json = JSON.parse(text);
    json.version = 3;
    const e = errorOf(() => validateBundle(json, 'new.json'));
    expect(e.where).toBe('version');
    expect(e.message).toMatch(/newer/);
    expect(errorOf(() => validateBundle({ ...json, format: 'other' })).where).toBe('format');
    expect(errorOf(() => parseBundle('{"format": ', 'bad.json')).where).toBe('JSON');
    expect(errorOf(() => validateBundle([])).where).toBe('(root)');
  });

  it("reads version 1 bundles as 'restart' and rejects a chain state they cannot have", () => {
    const v1 = JSON.parse(text);
    v1.version = 1;
    delete v1.chainState;
    expect(validateBundle(v1).chainState).toBe('restart');
    expect(errorOf(() => validateBundle({ ...v1, chainState: 'carried' }, 'v1.json')).where).toBe(
      'chainState',
    );
    expect(errorOf(() => validateBundle({ ...JSON.parse(text), chainState: 'sideways' })).where).toBe(
      'chainState',
    );
  });
});

describe('training determinism', () => {
  it('trains byte-identical bundles for the same seed (including the coupled model)', async () => {
    const { trainBundle } = await import('../../src/models/train-bundle.ts');
    const { syntheticEpisode } = await import('./synthetic-episodes.ts');
    const eps = [syntheticEpisode(300, 6), syntheticEpisode(301, 6)];
    const run = (seed: number) =>
      serializeBundle(
        trainBundle(
          eps.map((e) => e.episode),
          eps.map((e) => e.features),
          { seed, quick: true, minSegments: 2, minFrames: 100 },
          { trainingSubjects: ['s1'], date: 'fixed' },
        ),
      ).replace(/"trainingSeconds":[^,]+,/, '');
    const a = run(11);
    expect(run(11)).toBe(a);
    expect(run(12)).not.toBe(a);
  }, 180_000);
});

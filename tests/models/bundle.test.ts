import { describe, expect, it } from 'vitest';
import { FormatError } from '../../src/core/errors.ts';
import { GENERATOR_KEYS } from '../../src/core/phonemes.ts';
import { readFileSync } from 'node:fs';
import { BUNDLE_VERSION, parseBundle, serializeBundle, validateBundle } from '../../src/models/bundle.ts';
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
    expect(bundle.version).toBe(3);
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
    json.version = BUNDLE_VERSION + 1;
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

describe('a coupling shared by the generators (version 3)', () => {
  // A carried bundle written by version 2 (each generator has its own copy of the one coupling).
  const FIXTURE = 'tests/fixtures/golden/bundle.json';
  const v2Text = readFileSync(FIXTURE, 'utf8');
  const v2 = parseBundle(v2Text, FIXTURE);

  it('is written once and read back into every generator, the models unchanged', () => {
    expect(JSON.parse(v2Text).version).toBe(2);
    const text = serializeBundle(v2);
    const json = JSON.parse(text);
    expect(json.version).toBe(3);
    expect(json.sharedCoupling.U).toHaveLength(6);
    const withCt = Object.values(json.generators as Record<string, { ctplhmm: object | null }>).filter(
      (g) => g.ctplhmm,
    );
    expect(withCt.length).toBeGreaterThan(1);
    for (const g of withCt) expect(g.ctplhmm).not.toHaveProperty('U');
    expect(text.length).toBeLessThan(0.8 * serializeBundle({ ...v2, generators: {} }).length + v2Text.length);
    expect(text.length).toBeLessThan(v2Text.length);
    const again = parseBundle(text, 'v3.json');
    expect(again.generators).toEqual(v2.generators);
    expect(serializeBundle(again)).toBe(text);
  });

  it('keeps a generator with a coupling of its own, and writes per-generator couplings when they differ', () => {
    const json = JSON.parse(serializeBundle(v2));
    const key = Object.keys(json.generators).find((k) => json.generators[k].ctplhmm)!;
    const own = structuredClone(json.sharedCoupling.U);
    own[0][1][0][0] = 0.25;
    json.generators[key].ctplhmm.U = own;
    const b = validateBundle(json, 'v3.json');
    expect(b.generators[key].ctplhmm!.U[0][1][0][0]).toBe(own[0][1][0][0]);
    const other = Object.keys(json.generators).find((k) => k !== key && json.generators[k].ctplhmm)!;
    expect(b.generators[other].ctplhmm!.U).toEqual(json.sharedCoupling.U);
    const text = serializeBundle(b);
    expect(JSON.parse(text)).not.toHaveProperty('sharedCoupling');
    expect(parseBundle(text).generators).toEqual(b.generators);
  });

  it('names what is wrong: a malformed shared coupling, one in an older version, a generator left without', () => {
    const json = JSON.parse(serializeBundle(v2));
    const bad = structuredClone(json);
    bad.sharedCoupling.U[2][0][1][3] = 'x';
    expect(errorOf(() => validateBundle(bad, 'v3.json')).message).toBe(
      'v3.json: sharedCoupling.U[2][0][1][3]: expected number, found string',
    );
    const old = structuredClone(json);
    old.version = 2;
    expect(errorOf(() => validateBundle(old, 'v2.json')).message).toMatch(
      /^v2\.json: sharedCoupling: expected absent in a version 1 or 2 bundle/,
    );
    const none = structuredClone(json);
    delete none.sharedCoupling;
    const key = Object.keys(none.generators).find((k) => none.generators[k].ctplhmm)!;
    expect(errorOf(() => validateBundle(none, 'v3.json')).message).toMatch(
      new RegExp(`^v3\\.json: generators\\["${key}"\\]\\.ctplhmm\\.U: expected array`),
    );
  });
});

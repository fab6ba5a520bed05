import { describe, expect, it } from 'vitest';
import { FormatError } from '../../src/core/errors.ts';
import { parseManifest, validateManifest } from '../../src/study/manifest.ts';
import { makeManifest } from './fixture.ts';

// biome-ignore lint/suspicious/noExplicitAny: the test breaks arbitrary parts of the JSON
type Loose = Record<string, any>;
function broken(mutate: (m: Loose) => void): unknown {
  const m = structuredClone(makeManifest('pairwise', 3)) as Loose;
  mutate(m);
  return m;
}

function whereOf(json: unknown): string {
  try {
    validateManifest(json, 'study/x/manifest.json');
  } catch (e) {
    expect(e).toBeInstanceOf(FormatError);
    expect((e as FormatError).file).toBe('study/x/manifest.json');
    return (e as FormatError).where;
  }
  throw new Error('accepted a malformed manifest');
}

describe('study manifest schema', () => {
  it('accepts the fixture and round-trips through JSON', () => {
    const m = makeManifest('likert', 5);
    expect(parseManifest(JSON.stringify(m))).toEqual(m);
  });

  it('names the JSON path of the first problem', () => {
    expect(whereOf(broken((m) => (m.format = 'other')))).toBe('format');
    expect(whereOf(broken((m) => (m.version = 2)))).toBe('version');
    expect(whereOf(broken((m) => (m.design = 'ranking')))).toBe('design');
    expect(whereOf(broken((m) => (m.samples[1].stimuli[0].motion = '../../etc/passwd')))).toBe(
      'samples[1].stimuli[0].motion',
    );
    expect(whereOf(broken((m) => (m.samples[2].durationS = 'ten')))).toBe('samples[2].durationS');
    expect(whereOf(broken((m) => (m.samples[0].stimuli[1].condition = 'lhmm')))).toBe(
      'samples[0].stimuli[1].condition',
    );
    expect(whereOf(broken((m) => m.samples[0].stimuli.pop()))).toBe('samples[0].stimuli');
    expect(whereOf(broken((m) => (m.samples[1].stimuli[0].id = m.samples[0].stimuli[0].id)))).toBe(
      'samples[1].stimuli[0].id',
    );
    expect(whereOf(broken((m) => (m.samples[0].extra = 1)))).toBe('samples[0].extra');
    expect(whereOf(broken((m) => (m.questions[0].id = 'beauty')))).toBe('questions[0].id');
    expect(whereOf(broken((m) => m.samples[0].stimuli.reverse()))).toBe('samples[0].stimuli[0].condition');
    expect(
      whereOf(
        broken((m) => {
          m.design = 'likert';
          m.likert = null;
        }),
      ),
    ).toBe('likert');
    expect(whereOf(broken((m) => delete m.seed))).toBe('seed');
    expect(whereOf([])).toBe('(root)');
  });

  it('reports invalid JSON as a FormatError', () => {
    expect(() => parseManifest('{"format":', 'm.json')).toThrow(/m\.json: JSON: expected valid JSON/);
  });
});

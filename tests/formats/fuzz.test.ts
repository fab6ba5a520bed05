import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { FormatError } from '../../src/core/errors.ts';
import { Rng } from '../../src/core/prng.ts';
import { parseBvh } from '../../src/formats/bvh.ts';
import { bvhToMotion } from '../../src/formats/bvh-motion.ts';
import { readLaughTextGrid } from '../../src/formats/laugh-textgrid.ts';
import { readMotionCsv } from '../../src/formats/motion-csv.ts';
import { encodeText } from '../../src/formats/text-encoding.ts';

/** Random damage: truncation, deleted/duplicated spans, stray quotes, digits and line breaks. */
function damage(text: string, rng: Rng): string {
  let s = text;
  const edits = 1 + rng.int(3);
  for (let e = 0; e < edits; e++) {
    const at = rng.int(Math.max(1, s.length));
    switch (rng.int(5)) {
      case 0:
        s = s.slice(0, at);
        break;
      case 1:
        s = s.slice(0, at) + s.slice(at + 1 + rng.int(20));
        break;
      case 2:
        s =
          s.slice(0, at) + ['"', '{', '}', '\n', ',', '-', 'e9', '1e999', '\u0000'][rng.int(9)] + s.slice(at);
        break;
      case 3:
        s = s.slice(0, at) + s.slice(Math.max(0, at - 30), at) + s.slice(at);
        break;
      default:
        s = s.slice(0, at) + String(rng.int(1000)) + s.slice(at + 1);
    }
  }
  return s;
}

function onlyFormatErrors(
  name: string,
  good: string,
  read: (s: string | Uint8Array) => unknown,
  trials: number,
) {
  it(`${name}: damaged input reads or fails with a FormatError, never anything else`, () => {
    const rng = new Rng(`fuzz-${name}`);
    let failures = 0;
    for (let t = 0; t < trials; t++) {
      const text = damage(good, rng);
      const input = t % 3 === 0 ? encodeText(text, t % 2 ? 'utf-16le' : 'utf-16be') : text;
      try {
        read(input);
      } catch (e) {
        if (!(e instanceof FormatError))
          throw new Error(`trial ${t}: ${String(e)}\n---\n${text.slice(0, 400)}`);
        failures++;
      }
    }
    expect(failures).toBeGreaterThan(trials / 10); // the damage does break files
  });
}

describe('fuzzed text formats', () => {
  onlyFormatErrors(
    'TextGrid',
    readFileSync('tests/fixtures/formats/praat-long.TextGrid', 'utf8'),
    (s) => readLaughTextGrid(s, 'f'),
    600,
  );
  onlyFormatErrors(
    'TextGrid short',
    readFileSync('tests/fixtures/formats/praat-short.TextGrid', 'utf8'),
    (s) => readLaughTextGrid(s, 'f'),
    600,
  );
  onlyFormatErrors(
    'motion CSV',
    readFileSync('tests/fixtures/handmade-corpus/s02/laugh_b.motion.csv', 'utf8'),
    (s) => readMotionCsv(s, 'f'),
    600,
  );
  onlyFormatErrors(
    'BVH',
    readFileSync('tests/fixtures/formats/mixamo-laugh.bvh', 'utf8'),
    (s) => bvhToMotion(parseBvh(s, 'f'), { file: 'f' }),
    600,
  );
});

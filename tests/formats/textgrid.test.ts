import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import type { PhoneSegment } from '../../src/core/types.ts';
import { readLaughTextGrid, writeLaughTextGrid } from '../../src/formats/laugh-textgrid.ts';
import { encodeText } from '../../src/formats/text-encoding.ts';
import { parseTextGrid, type TextGrid, writeTextGrid } from '../../src/formats/textgrid.ts';
import { formatError } from './format-error.ts';

const FIX = 'tests/fixtures/formats';
const fixture = (name: string) => new Uint8Array(readFileSync(`${FIX}/${name}`));

/** Capture the FormatError thrown by fn. */

// The fixtures were saved by Praat 6.1.38 itself (through parselmouth): "Save as text file" and
// "Save as short text file"; the *-utf16 ones hold non-Latin-1 characters, so Praat wrote UTF-16 BE.
const PRAAT_PHONES = ['', 'fricative', 'a', 'fricative', 'ic', 'sil', 'glotstop'];
const PRAAT_BOUNDS = [0, 0.3, 0.45, 0.52, 0.7, 0.81, 1.1, 1.5];

describe('parseTextGrid on files written by Praat', () => {
  for (const [name, last] of [
    ['praat-long.TextGrid', 'end'],
    ['praat-short.TextGrid', 'end'],
    ['praat-utf16.TextGrid', 'vowel ɪ 😀'],
    ['praat-short-utf16.TextGrid', 'vowel ɪ 😀'],
  ] as const) {
    it(name, () => {
      const tg = parseTextGrid(fixture(name), name);
      expect(tg.xmin).toBe(0);
      expect(tg.xmax).toBe(1.5);
      expect(tg.tiers.map((t) => [t.name, t.kind])).toEqual([
        ['phones', 'interval'],
        ['intensity', 'interval'],
        ['events', 'point'],
      ]);
      const phones = tg.tiers[0];
      if (phones.kind !== 'interval') throw new Error('phones');
      expect(phones.intervals.map((i) => i.text)).toEqual(PRAAT_PHONES);
      expect(phones.intervals.map((i) => i.xmin)).toEqual(PRAAT_BOUNDS.slice(0, -1));
      expect(phones.intervals.map((i) => i.xmax)).toEqual(PRAAT_BOUNDS.slice(1));
      const events = tg.tiers[2];
      if (events.kind !== 'point') throw new Error('events');
      expect(events.points).toEqual([
        { time: 0.5, mark: 'say "hi"' },
        { time: 1.2, mark: last },
      ]);
    });
  }

  it('writes the long and short formats byte for byte as Praat does', () => {
    for (const [name, format] of [
      ['praat-long.TextGrid', 'long'],
      ['praat-short.TextGrid', 'short'],
    ] as const) {
      const text = readFileSync(`${FIX}/${name}`, 'utf8');
      expect(writeTextGrid(parseTextGrid(text, name), { format })).toBe(text);
    }
  });

  it('reads the laughter layer: empty = sil, aliases with a warning, intensities', () => {
    const { phones, warnings } = readLaughTextGrid(fixture('praat-long.TextGrid'), 'praat-long.TextGrid');
    expect(phones.map((p) => `${p.label}:${p.intensity}`)).toEqual([
      'sil:null',
      'fricative:high',
      'a:high',
      'fricative:low',
      'ic:low',
      'sil:null',
      'plosive:low',
    ]);
    expect(phones[3]).toEqual({ label: 'fricative', intensity: 'low', start: 0.52, end: 0.7 });
    expect(warnings).toHaveLength(1);
    expect(warnings[0]).toMatch(/interval 7.*glotstop.*plosive/);
  });
});

describe('TextGrid round trips', () => {
  const tg: TextGrid = {
    xmin: 0,
    xmax: 2.0000000000000004,
    tiers: [
      {
        kind: 'interval',
        name: 'words "quoted"',
        xmin: 0,
        xmax: 2.0000000000000004,
        intervals: [
          { xmin: 0, xmax: 0.1 + 0.2, text: 'he said ""no"" and "yes"' },
          { xmin: 0.1 + 0.2, xmax: 1.25, text: 'multi\nline ! not a comment' },
          { xmin: 1.25, xmax: 2.0000000000000004, text: 'ünïcödé ɪ 😀 "' },
        ],
      },
      { kind: 'point', name: 'p', xmin: 0, xmax: 2.0000000000000004, points: [{ time: 1e-7, mark: '' }] },
      { kind: 'interval', name: 'empty', xmin: 0, xmax: 2.0000000000000004, intervals: [] },
    ],
  };
  for (const format of ['long', 'short'] as const) {
    for (const enc of ['utf-8', 'utf-8-bom', 'utf-16le', 'utf-16be'] as const) {
      it(`${format} format, ${enc}`, () => {
        const text = writeTextGrid(tg, { format });
        const bytes = enc === 'utf-8-bom' ? encodeText(text, 'utf-8', true) : encodeText(text, enc);
        expect(parseTextGrid(bytes, 'rt.TextGrid')).toEqual(tg);
      });
    }
  }

  it('a tier-less TextGrid', () => {
    const empty: TextGrid = { xmin: 0, xmax: 1, tiers: [] };
    expect(parseTextGrid(writeTextGrid(empty), 'e')).toEqual(empty);
    expect(parseTextGrid(writeTextGrid(empty, { format: 'short' }), 'e')).toEqual(empty);
  });

  it('reads a hand-made file with comments, CRLF and units after numbers (as Praat tolerates)', () => {
    const text = [
      'File type = "ooTextFile"',
      'Object class = "TextGrid"',
      '! a comment with "quotes" and 12 numbers',
      '0s 1s <exists> 2',
      '"IntervalTier" "phones" 0 1 2 ! class, name, xmin, xmax, size',
      '0 0.4 "fricative"',
      '0.4 1 ""',
      '"IntervalTier" "intensity" 0 1 1',
      '0 1 "high"',
    ].join('\r\n');
    const { phones } = readLaughTextGrid(text, 'hand.TextGrid');
    expect(phones).toEqual([
      { label: 'fricative', intensity: 'high', start: 0, end: 0.4 },
      { label: 'sil', intensity: null, start: 0.4, end: 1 },
    ]);
  });
});

describe('laughter TextGrid writer/reader', () => {
  const phones: PhoneSegment[] = [
    { label: 'sil', intensity: null, start: 0, end: 0.21 },
    { label: 'fricative', intensity: 'high', start: 0.21, end: 0.33 },
    { label: 'a', intensity: 'high', start: 0.33, end: 0.44 },
    { label: 'ne', intensity: 'low', start: 0.6, end: 0.9 },
  ];
  for (const format of ['long', 'short'] as const) {
    it(`round trip (${format}); gaps and the tail to xmax become silence`, () => {
      const text = writeLaughTextGrid(phones, { format, xmax: 1.5 });
      const back = readLaughTextGrid(encodeText(text, 'utf-16le'), 'x.TextGrid');
      expect(back.warnings).toEqual([]);
      expect(back.phones).toEqual([
        ...phones.slice(0, 3),
        { label: 'sil', intensity: null, start: 0.44, end: 0.6 },
        phones[3],
        { label: 'sil', intensity: null, start: 0.9, end: 1.5 },
      ]);
    });
  }
});

describe('TextGrid errors name file and place', () => {
  const good = writeLaughTextGrid([
    { label: 'fricative', intensity: 'low', start: 0, end: 0.2 },
    { label: 'a', intensity: 'low', start: 0.2, end: 0.3 },
    { label: 'e', intensity: 'high', start: 0.3, end: 0.4 },
  ]);

  it('unknown label: file, tier, interval number and the allowed labels', () => {
    const bad = good.replace('text = "e"', 'text = "giggle"');
    const e = formatError(() => readLaughTextGrid(bad, 'ep1.TextGrid'));
    expect(e.file).toBe('ep1.TextGrid');
    expect(e.message).toContain('tier "phones", interval 3');
    expect(e.message).toContain('"giggle"');
    expect(e.message).toContain('sil, ne, click, nasal, plosive, fricative, ic, e, o, grunt, cackle, a');
  });

  it('missing intensity of a non-silent phone names the interval', () => {
    const bad = good.replace('text = "high"', 'text = ""');
    const e = formatError(() => readLaughTextGrid(bad, 'ep2.TextGrid'));
    expect(e.message).toMatch(
      /^ep2\.TextGrid: tier "phones", interval 3 \(0\.3-0\.4 s\): expected an intensity/,
    );
  });

  it('a bad intensity label names the intensity interval', () => {
    const bad = good.replace('text = "high"', 'text = "loud"');
    expect(formatError(() => readLaughTextGrid(bad, 'f')).message).toContain('tier "intensity", interval 3');
  });

  it('no phones tier, no intensity tier', () => {
    const noPhones = good.replace('name = "phones"', 'name = "words"');
    expect(formatError(() => readLaughTextGrid(noPhones, 'f')).message).toContain(
      'an interval tier named "phones"',
    );
    const tg = parseTextGrid(good, 'f');
    tg.tiers = tg.tiers.slice(0, 1);
    expect(formatError(() => readLaughTextGrid(writeTextGrid(tg), 'f')).message).toContain(
      'no tier "intensity"',
    );
  });

  it('truncated file: names the line and what was expected', () => {
    const lines = good.split('\n');
    const cut = lines.slice(0, 20).join('\n');
    const e = formatError(() => parseTextGrid(cut, 'cut.TextGrid'));
    expect(e.message).toMatch(
      /^cut\.TextGrid: end of file: expected a (number|quoted string) \(.*interval \d of tier "phones"\)/,
    );
    const e2 = formatError(() => parseTextGrid(good.slice(0, good.indexOf('"fricative"') + 4), 'q.TextGrid'));
    expect(e2.message).toMatch(/q\.TextGrid: line 18: expected a closing double quote/);
  });

  it('wrong header, other object class, binary, empty, zero-length bytes', () => {
    expect(formatError(() => parseTextGrid('hello world', 'h')).message).toContain(
      'expected a quoted string (File type)',
    );
    expect(formatError(() => parseTextGrid('File type = "csv"', 'h')).message).toContain(
      'File type = "ooTextFile"',
    );
    const pitch = good.replace('"TextGrid"', '"Pitch 1"');
    expect(formatError(() => parseTextGrid(pitch, 'p')).message).toContain(
      'p: line 2: expected Object class = "TextGrid"',
    );
    expect(formatError(() => parseTextGrid('ooBinaryFile\x08TextGrid', 'b')).message).toContain('binary');
    expect(formatError(() => parseTextGrid(new Uint8Array(0), 'z.TextGrid')).message).toBe(
      'z.TextGrid: byte 0: expected a Praat TextGrid text file, found an empty file',
    );
  });

  it('bad numbers and inconsistent intervals name the line', () => {
    const badNum = good.replace('xmax = 0.2 ', 'xmax = zero ');
    expect(formatError(() => parseTextGrid(badNum, 'n')).message).toMatch(
      /^n: line 1[0-9]: expected a number \(xmax of interval 1/,
    );
    const gap = good.replace(/xmin = 0\.2 /, 'xmin = 0.25 ');
    expect(formatError(() => parseTextGrid(gap, 'g')).message).toMatch(
      /tier "phones", interval 2: expected intervals without gaps/,
    );
    const neg = good.replace('size = 3 ', 'size = -1 ');
    expect(formatError(() => parseTextGrid(neg, 's')).message).toContain('expected a count >= 0');
    const cls = good.replace('"IntervalTier"', '"FancyTier"');
    expect(formatError(() => parseTextGrid(cls, 'c')).message).toContain(
      'class "IntervalTier" or "TextTier"',
    );
  });
});

/**
 * Praat TextGrid, text formats only (long "ooTextFile" with `key = value` labels, and the short one).
 *
 * Praat reads both formats the same way: the file is a sequence of free-standing numbers, strings in
 * double quotes (a quote inside is written "") and the flags <exists>/<absent>; every other word
 * (`xmin =`, `item [1]:`, `intervals: size =`) is a label and ignored, and `!` starts a comment to the
 * end of the line. A number is free-standing when it starts a whitespace-separated word, so the 1 of
 * `[1]` is not one; trailing letters (`0s`) are tolerated as Praat does. This reader follows that rule,
 * so it reads long, short and hand-made files alike.
 */
import { FormatError } from '../core/errors.ts';
import { checkTextSize, MAX_TEXTGRID_ITEMS, MAX_TEXTGRID_TIERS, PREVIEW_CHARS } from './limits.ts';
import { decodeText } from './text-encoding.ts';

export interface TextGridInterval {
  xmin: number;
  xmax: number;
  text: string;
}
export interface TextGridPoint {
  time: number;
  mark: string;
}
export interface IntervalTier {
  kind: 'interval';
  name: string;
  xmin: number;
  xmax: number;
  intervals: TextGridInterval[];
}
export interface PointTier {
  kind: 'point';
  name: string;
  xmin: number;
  xmax: number;
  points: TextGridPoint[];
}
export type TextGridTier = IntervalTier | PointTier;
export interface TextGrid {
  xmin: number;
  xmax: number;
  tiers: TextGridTier[];
}
export type TextGridFormat = 'long' | 'short';

type Token =
  | { kind: 'number'; value: number; line: number; raw: string }
  | { kind: 'string'; value: string; line: number }
  | { kind: 'flag'; value: boolean; line: number };

const NUMBER_PREFIX = /^[+-]?(?:\d+\.?\d*|\d*\.\d+)(?:[eE][+-]?\d+)?/;

function isSpace(c: number): boolean {
  return c === 32 || c === 9 || c === 10 || c === 13 || c === 12 || c === 11 || c === 0xa0 || c === 0xfeff;
}

function tokenize(text: string, file: string): Token[] {
  const tokens: Token[] = [];
  let line = 1;
  let i = 0;
  const n = text.length;
  while (i < n) {
    const c = text.charCodeAt(i);
    if (c === 10) {
      line++;
      i++;
      continue;
    }
    if (isSpace(c)) {
      i++;
      continue;
    }
    if (c === 33 /* ! */) {
      while (i < n && text.charCodeAt(i) !== 10) i++;
      continue;
    }
    if (c === 34 /* " */) {
      const startLine = line;
      let value = '';
      let j = i + 1;
      for (;;) {
        const q = text.indexOf('"', j);
        if (q < 0) throw new FormatError(file, `line ${startLine}`, 'a closing double quote for this string');
        const chunk = text.slice(j, q);
        for (let k = 0; k < chunk.length; k++) if (chunk.charCodeAt(k) === 10) line++;
        value += chunk;
        if (text.charCodeAt(q + 1) === 34) {
          value += '"';
          j = q + 2;
        } else {
          i = q + 1;
          break;
        }
      }
      tokens.push({ kind: 'string', value, line: startLine });
      continue;
    }
    // A word: up to whitespace or a quote.
    let j = i;
    while (j < n && !isSpace(text.charCodeAt(j)) && text.charCodeAt(j) !== 34) j++;
    const word = text.slice(i, j);
    i = j;
    if (word === '<exists>') tokens.push({ kind: 'flag', value: true, line });
    else if (word === '<absent>') tokens.push({ kind: 'flag', value: false, line });
    else {
      const m = NUMBER_PREFIX.exec(word);
      // Praat: a number must start with a digit or a sign followed by a digit (not ".5").
      if (m && /^[+-]?\d/.test(word)) tokens.push({ kind: 'number', value: Number(m[0]), line, raw: word });
    }
  }
  return tokens;
}

/** A quoted string for an error message, cut to PREVIEW_CHARS. */
export function short(s: string): string {
  return s.length > PREVIEW_CHARS ? `"${s.slice(0, PREVIEW_CHARS)}..."` : `"${s}"`;
}

/** What a token is read as; a function when building the text per interval would cost more than the read. */
type What = string | (() => string);
const say = (what: What): string => (typeof what === 'string' ? what : what());

class TokenReader {
  pos = 0;
  constructor(
    private readonly tokens: Token[],
    private readonly file: string,
  ) {}
  private where(): string {
    const t = this.tokens[this.pos];
    return t ? `line ${t.line}` : 'end of file';
  }
  private found(): string {
    const t = this.tokens[this.pos];
    if (!t) return 'end of file';
    if (t.kind === 'string') return `string ${short(t.value)}`;
    if (t.kind === 'flag') return t.value ? '<exists>' : '<absent>';
    return `number ${t.raw.slice(0, PREVIEW_CHARS)}`;
  }
  number(what: What): number {
    const t = this.tokens[this.pos];
    if (t?.kind !== 'number' || !Number.isFinite(t.value)) {
      throw new FormatError(this.file, this.where(), `a number (${say(what)})`, this.found());
    }
    this.pos++;
    return t.value;
  }
  count(what: What, limit: number): number {
    const line = this.where();
    const v = this.number(what);
    if (!Number.isInteger(v) || v < 0)
      throw new FormatError(this.file, line, `a count >= 0 (${say(what)})`, String(v));
    if (v > limit)
      throw new FormatError(this.file, line, `a count <= ${limit} (${say(what)}, input limit)`, String(v));
    return v;
  }
  string(what: What): string {
    const t = this.tokens[this.pos];
    if (t?.kind !== 'string')
      throw new FormatError(this.file, this.where(), `a quoted string (${say(what)})`, this.found());
    this.pos++;
    return t.value;
  }
  flag(what: What): boolean {
    const t = this.tokens[this.pos];
    if (t?.kind !== 'flag')
      throw new FormatError(this.file, this.where(), `<exists> or <absent> (${say(what)})`, this.found());
    this.pos++;
    return t.value;
  }
  line(): string {
    return this.where();
  }
  atEnd(): boolean {
    return this.pos >= this.tokens.length;
  }
}

/** Parse a TextGrid in long or short text format from bytes (any supported encoding) or a string. */
export function parseTextGrid(input: Uint8Array | string, file: string): TextGrid {
  checkTextSize(input, file);
  const { text } = decodeText(input);
  if (text.trim() === '')
    throw new FormatError(file, 'byte 0', 'a Praat TextGrid text file', 'an empty file');
  if (text.startsWith('ooBinaryFile')) {
    throw new FormatError(file, 'byte 0', 'a TextGrid in text format (long or short)', 'a binary Praat file');
  }
  const r = new TokenReader(tokenize(text, file), file);
  const fileType = r.string('File type');
  if (!fileType.startsWith('ooTextFile')) {
    throw new FormatError(file, 'line 1', 'File type = "ooTextFile"', short(fileType));
  }
  const objectLine = r.line();
  const objectClass = r.string('Object class');
  if (objectClass !== 'TextGrid')
    throw new FormatError(file, objectLine, 'Object class = "TextGrid"', short(objectClass));
  const xmin = r.number('TextGrid xmin');
  const xmax = r.number('TextGrid xmax');
  if (xmax < xmin) throw new FormatError(file, r.line(), 'TextGrid xmax >= xmin', `${xmin}..${xmax}`);
  const hasTiers = r.flag('tiers?');
  const nTiers = hasTiers ? r.count('number of tiers', MAX_TEXTGRID_TIERS) : 0;
  const tiers: TextGridTier[] = [];
  for (let t = 0; t < nTiers; t++) {
    const classLine = r.line();
    const cls = r.string(`class of tier ${t + 1}`);
    const name = r.string(`name of tier ${t + 1}`);
    // Bounded once: messages for every interval are built from it.
    const tn = short(name);
    const txmin = r.number(`xmin of tier ${tn}`);
    const txmax = r.number(`xmax of tier ${tn}`);
    const size = r.count(`size of tier ${tn}`, MAX_TEXTGRID_ITEMS);
    if (cls === 'IntervalTier') {
      const intervals: TextGridInterval[] = [];
      for (let k = 0; k < size; k++) {
        const at = r.line();
        const a = r.number(() => `xmin of interval ${k + 1} of tier ${tn}`);
        const b = r.number(() => `xmax of interval ${k + 1} of tier ${tn}`);
        const label = r.string(() => `text of interval ${k + 1} of tier ${tn}`);
        if (b < a)
          throw new FormatError(file, `${at}, tier ${tn}, interval ${k + 1}`, 'xmax >= xmin', `${a}..${b}`);
        const prev = intervals[k - 1];
        if (prev && Math.abs(prev.xmax - a) > 1e-9 * Math.max(1, Math.abs(a))) {
          throw new FormatError(
            file,
            `${at}, tier ${tn}, interval ${k + 1}`,
            `intervals without gaps (xmin = previous xmax = ${prev.xmax})`,
            String(a),
          );
        }
        intervals.push({ xmin: a, xmax: b, text: label });
      }
      tiers.push({ kind: 'interval', name, xmin: txmin, xmax: txmax, intervals });
    } else if (cls === 'TextTier' || cls === 'PointTier') {
      const points: TextGridPoint[] = [];
      for (let k = 0; k < size; k++) {
        const time = r.number(() => `time of point ${k + 1} of tier ${tn}`);
        const mark = r.string(() => `mark of point ${k + 1} of tier ${tn}`);
        points.push({ time, mark });
      }
      tiers.push({ kind: 'point', name, xmin: txmin, xmax: txmax, points });
    } else {
      throw new FormatError(
        file,
        `${classLine}, tier ${t + 1}`,
        'class "IntervalTier" or "TextTier"',
        short(cls),
      );
    }
  }
  return { xmin, xmax, tiers };
}

/** Praat's quoting: a string in double quotes, an inner quote doubled. */
function quotePraat(s: string): string {
  return `"${s.replaceAll('"', '""')}"`;
}

/** Shortest decimal that reads back as the same double (Praat writes 17 significant digits at most). */
function num(x: number): string {
  return Object.is(x, -0) ? '0' : String(x);
}

/** Write a TextGrid as Praat does ("Save as text file" = long, "Save as short text file" = short). */
export function writeTextGrid(tg: TextGrid, options: { format?: TextGridFormat } = {}): string {
  const format = options.format ?? 'long';
  const out: string[] = ['File type = "ooTextFile"', 'Object class = "TextGrid"', ''];
  if (format === 'short') {
    out.push(num(tg.xmin), num(tg.xmax));
    out.push(tg.tiers.length > 0 ? '<exists>' : '<absent>');
    if (tg.tiers.length > 0) out.push(String(tg.tiers.length));
    for (const tier of tg.tiers) {
      out.push(quotePraat(tier.kind === 'interval' ? 'IntervalTier' : 'TextTier'), quotePraat(tier.name));
      out.push(num(tier.xmin), num(tier.xmax));
      if (tier.kind === 'interval') {
        out.push(String(tier.intervals.length));
        for (const iv of tier.intervals) out.push(num(iv.xmin), num(iv.xmax), quotePraat(iv.text));
      } else {
        out.push(String(tier.points.length));
        for (const p of tier.points) out.push(num(p.time), quotePraat(p.mark));
      }
    }
  } else {
    out.push(`xmin = ${num(tg.xmin)} `, `xmax = ${num(tg.xmax)} `);
    if (tg.tiers.length === 0) out.push('tiers? <absent> ');
    else {
      out.push('tiers? <exists> ', `size = ${tg.tiers.length} `, 'item []: ');
      tg.tiers.forEach((tier, t) => {
        out.push(`    item [${t + 1}]:`);
        out.push(`        class = ${quotePraat(tier.kind === 'interval' ? 'IntervalTier' : 'TextTier')} `);
        out.push(`        name = ${quotePraat(tier.name)} `);
        out.push(`        xmin = ${num(tier.xmin)} `, `        xmax = ${num(tier.xmax)} `);
        if (tier.kind === 'interval') {
          out.push(`        intervals: size = ${tier.intervals.length} `);
          tier.intervals.forEach((iv, k) => {
            out.push(`        intervals [${k + 1}]:`);
            out.push(`            xmin = ${num(iv.xmin)} `, `            xmax = ${num(iv.xmax)} `);
            out.push(`            text = ${quotePraat(iv.text)} `);
          });
        } else {
          out.push(`        points: size = ${tier.points.length} `);
          tier.points.forEach((p, k) => {
            out.push(`        points [${k + 1}]:`);
            out.push(`            number = ${num(p.time)} `, `            mark = ${quotePraat(p.mark)} `);
          });
        }
      });
    }
  }
  return `${out.join('\n')}\n`;
}

/**
 * Structure-aware mutators for the fuzz campaign. Each takes a well-formed seed input and returns a
 * damaged one: byte-level damage (bit flips, truncations, deleted or repeated spans), token-level damage
 * (numbers replaced by huge, tiny, negative or non-finite ones; stray delimiters) and format-level damage
 * (deep nesting of BVH joints or JSON values, repeated rows and intervals, JSON values of the wrong type).
 */
import type { Rng } from '../../src/core/prng.ts';

/** Numbers that break assumptions: overflow, limits of int32/uint32/2^53, subnormals, non-finite spellings. */
export const NASTY_NUMBERS = [
  '1e308',
  '1.797e308',
  '-1.797e308',
  '1e999',
  '-1e999',
  '1e5',
  '100000',
  '3600',
  '3601',
  '2147483647',
  '2147483648',
  '4294967295',
  '9007199254740993',
  '1e-320',
  '-0',
  '0',
  '-1',
  '10',
  '0.0000001',
  'NaN',
  'Infinity',
  '0x7fffffff',
];

const STRAY = [
  '"',
  '{',
  '}',
  '[',
  ']',
  '\n',
  '\r\n',
  ',',
  '-',
  '\u0000',
  '\t',
  ' ',
  'e9',
  '""',
  ':',
  '!',
  '\ufeff',
];

/** Inputs are kept to this size (the campaign's figures are for inputs of at most 1 MB). */
export const MAX_INPUT = 1024 * 1024;

const pick = <T>(rng: Rng, xs: readonly T[]): T => xs[rng.int(xs.length)];
/** Repetitions of a piece of `len` characters that keep the result near MAX_INPUT at most. */
const fitReps = (times: number, len: number) =>
  Math.max(1, Math.min(times, Math.floor(MAX_INPUT / Math.max(1, len))));

/** Positions of the numbers in a text. */
function numberSpans(s: string): [number, number][] {
  const out: [number, number][] = [];
  const re = /[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?/g;
  for (let m = re.exec(s); m && out.length < 20_000; m = re.exec(s))
    out.push([m.index, m.index + m[0].length]);
  return out;
}

function lineStarts(s: string): number[] {
  const out = [0];
  for (let i = s.indexOf('\n'); i >= 0 && out.length < 100_000; i = s.indexOf('\n', i + 1)) out.push(i + 1);
  return out;
}

/** One text edit. `deep` gives the format's nesting construct (opening and closing text), if any. */
function textEdit(s: string, rng: Rng, deep?: (n: number) => [string, string]): string {
  const at = rng.int(Math.max(1, s.length));
  switch (rng.int(10)) {
    case 0:
      return s.slice(0, at);
    case 1:
      return s.slice(0, at) + s.slice(at + 1 + rng.int(40));
    case 2:
      return s.slice(0, at) + pick(rng, STRAY) + s.slice(at);
    case 3: {
      // Repeat a span: a few times, or hundreds (many rows, intervals or joints).
      const from = Math.max(0, at - 1 - rng.int(120));
      const times = rng.int(4) === 0 ? 1 + rng.int(2000) : 1 + rng.int(3);
      return s.slice(0, at) + s.slice(from, at).repeat(fitReps(times, at - from)) + s.slice(at);
    }
    case 4:
    case 5: {
      const spans = numberSpans(s);
      if (spans.length === 0) return s;
      const [a, b] = pick(rng, spans);
      return s.slice(0, a) + pick(rng, NASTY_NUMBERS) + s.slice(b);
    }
    case 6: {
      // Whole lines: swap two, or repeat one many times.
      const ls = lineStarts(s);
      const i = rng.int(ls.length);
      const line = s.slice(ls[i], ls[i + 1] ?? s.length);
      if (rng.int(2))
        return s.slice(0, ls[i]) + line.repeat(fitReps(1 + rng.int(500), line.length)) + s.slice(ls[i]);
      const j = rng.int(ls.length);
      const other = s.slice(ls[j], ls[j + 1] ?? s.length);
      return s.slice(0, ls[i]) + other + s.slice(ls[i] + line.length);
    }
    case 7:
      if (deep) {
        const n = pick(rng, [10, 300, 5000, 50_000]);
        const [open, close] = deep(n);
        const cut = rng.int(3) === 0 ? close.slice(0, rng.int(close.length + 1)) : close;
        return s.slice(0, at) + open + cut + s.slice(at);
      }
      return s.slice(0, at) + s.slice(at).toUpperCase();
    case 8: {
      const spans = numberSpans(s);
      if (spans.length === 0) return s;
      const [a, b] = pick(rng, spans);
      return s.slice(0, a) + String(rng.int(1000) * (rng.int(2) ? 1 : -1)) + s.slice(b);
    }
    default:
      return (
        s.slice(0, at) +
        s.slice(at, at + 1 + rng.int(8)).replace(/./g, () => String.fromCharCode(rng.int(128))) +
        s.slice(at + 1)
      );
  }
}

/** Byte-level damage: bit flips, byte overwrites with extreme values, truncation, repeated spans. */
export function mutateBytes(b: Uint8Array, rng: Rng, hot: readonly number[] = []): Uint8Array {
  let out = Uint8Array.from(b);
  const edits = 1 + rng.int(4);
  for (let e = 0; e < edits; e++) {
    const at = Math.min(
      out.length,
      hot.length && rng.int(2) ? pick(rng, hot) : rng.int(Math.max(1, out.length)),
    );
    switch (rng.int(6)) {
      case 0:
        if (at < out.length) out[at] ^= 1 << rng.int(8);
        break;
      case 1:
        // A 32-bit field set to an extreme (sizes, rates, counts).
        for (let k = 0; k < 4 && at + k < out.length; k++)
          out[at + k] = pick(rng, [
            [0xff, 0xff, 0xff, 0xff],
            [0, 0, 0, 0],
            [0xff, 0xff, 0xff, 0x7f],
            [1, 0, 0, 0],
          ])[k];
        break;
      case 2:
        out = out.slice(0, at);
        break;
      case 3: {
        const from = Math.max(0, at - 1 - rng.int(64));
        const span = out.slice(from, at);
        const times = 1 + rng.int(rng.int(4) === 0 ? 200 : 3);
        const grown = new Uint8Array(out.length + span.length * times);
        grown.set(out.subarray(0, at));
        for (let t = 0; t < times; t++) grown.set(span, at + t * span.length);
        grown.set(out.subarray(at), at + span.length * times);
        out = grown;
        break;
      }
      case 4:
        {
          const cut = Math.min(out.length - at, 1 + rng.int(16));
          const shorter = new Uint8Array(out.length - cut);
          shorter.set(out.subarray(0, at));
          shorter.set(out.subarray(at + cut), at);
          out = shorter;
        }
        break;
      default:
        if (at < out.length) out[at] = rng.int(256);
    }
  }
  return out;
}

/** Text damage, 1-3 edits; now and then the text is then encoded and bit-flipped. */
export function mutateText(
  text: string,
  rng: Rng,
  deep?: (n: number) => [string, string],
): string | Uint8Array {
  let s = text;
  const edits = 1 + rng.int(3);
  for (let e = 0; e < edits; e++) s = textEdit(s, rng, deep);
  if (rng.int(8) === 0) return mutateBytes(new TextEncoder().encode(s), rng);
  return s;
}

/** Cuts an input to MAX_INPUT (a truncation is itself a fair mutation). */
export function capped(x: string | Uint8Array): string | Uint8Array {
  return x.length > MAX_INPUT ? x.slice(0, MAX_INPUT) : x;
}

const DEEP = '"__FUZZ_DEEP__"';

/** String(v), except for values String cannot convert (a "__proto__" edit can leave a null-prototype object). */
function safeString(v: unknown): string {
  try {
    return String(v);
  } catch {
    return '[object]';
  }
}

/** A random path into a JSON value (objects and arrays only). */
function randomPath(root: unknown, rng: Rng): (string | number)[] {
  const path: (string | number)[] = [];
  let v = root;
  for (let d = 0; d < 12; d++) {
    if (v === null || typeof v !== 'object') break;
    const keys: (string | number)[] = Array.isArray(v) ? v.map((_, i) => i) : Object.keys(v);
    if (keys.length === 0 || (d > 0 && rng.int(4) === 0)) break;
    const k = pick(rng, keys);
    path.push(k);
    v = (v as Record<string | number, unknown>)[k];
  }
  return path;
}

/**
 * JSON damage on the parsed seed: a value replaced by one of another type, an extreme number, a
 * prototype key name, a long string, a deep nesting; a field deleted or added; an array grown. Then
 * sometimes text damage on top.
 */
export function mutateJson(seed: string, rng: Rng): string | Uint8Array {
  const root = JSON.parse(seed) as Record<string, unknown>;
  let deepDepth = 0;
  const edits = 1 + rng.int(3);
  for (let e = 0; e < edits; e++) {
    const path = randomPath(root, rng);
    if (path.length === 0) continue;
    const last = path[path.length - 1];
    let parent: Record<string | number, unknown> = root;
    for (const p of path.slice(0, -1)) parent = parent[p] as Record<string | number, unknown>;
    switch (rng.int(9)) {
      case 0:
        parent[last] = Number(
          pick(
            rng,
            NASTY_NUMBERS.filter((n) => n !== 'NaN' && !n.startsWith('0x')),
          ),
        );
        break;
      case 1:
        parent[last] = pick(rng, [
          null,
          true,
          0,
          -1,
          1.5,
          '',
          [],
          {},
          'constructor',
          'toString',
          '__proto__',
        ]);
        break;
      case 2:
        if (Array.isArray(parent)) parent.splice(Number(last), 1);
        else delete parent[last];
        break;
      case 3:
        if (!Array.isArray(parent))
          parent[pick(rng, ['constructor', 'toString', '__proto__', 'extra', 'valueOf'])] = 1;
        break;
      case 4:
        if (Array.isArray(parent)) {
          const times = 1 + rng.int(rng.int(4) === 0 ? 2000 : 5);
          const item = parent[Number(last)];
          const each = JSON.stringify(item)?.length ?? 4;
          for (let t = 0; t < times && t * each < MAX_INPUT; t++) parent.push(item);
        } else parent[last] = [parent[last], parent[last]];
        break;
      case 5:
        deepDepth = pick(rng, [100, 10_000, 200_000]);
        parent[last] = DEEP.slice(1, -1);
        break;
      case 6:
        parent[last] = 'x'.repeat(pick(rng, [41, 1000, 100_000]));
        break;
      case 7:
        if (typeof parent[last] === 'number')
          parent[last] = (parent[last] as number) * pick(rng, [-1, 1e6, 1e-6, 2 ** 31]);
        else parent[last] = safeString(parent[last]);
        break;
      default:
        if (typeof parent[last] === 'string')
          parent[last] = pick(rng, ['constructor', 'toString', '__proto__', 'sil']);
        else parent[last] = { [pick(rng, ['__proto__', 'a'])]: parent[last] };
    }
  }
  let text = JSON.stringify(root);
  if (text.length > MAX_INPUT) text = text.slice(0, MAX_INPUT);
  if (deepDepth > 0) {
    const nest = rng.int(2) ? ['[', ']'] : ['{"a":', '}'];
    text = text.replace(DEEP, nest[0].repeat(deepDepth) + '0' + nest[1].repeat(deepDepth));
  }
  if (rng.int(6) === 0) return mutateText(text, rng);
  return text;
}

import type { z } from 'zod';
import { PREVIEW_CHARS } from './limits.ts';

/**
 * JSON path of a zod issue as text, e.g. samples[2].conditions[0].motion ("(root)" for the root). Keys
 * of the objects named in `records` (maps keyed by data, such as generators) are always quoted:
 * generators["a:high"].tplhmm.chains[2].W[3][1]. One writer for the bundle, the study manifest and the
 * study API, so every JSON error names its place the same way.
 */
export function issuePath(path: readonly PropertyKey[], records: ReadonlySet<string> = new Set()): string {
  let out = '';
  for (const [n, p] of path.entries()) {
    const inRecord = n > 0 && records.has(String(path[n - 1]));
    if (typeof p === 'number') out += `[${p}]`;
    else if (!inRecord && typeof p === 'string' && /^[A-Za-z_$][\w$]*$/.test(p))
      out += out === '' ? p : `.${p}`;
    else out += `[${JSON.stringify(String(p))}]`;
  }
  return out === '' ? '(root)' : out;
}

export function typeName(v: unknown): string {
  if (v === null) return 'null';
  if (Array.isArray(v)) return 'array';
  if (typeof v === 'number' && !Number.isFinite(v)) return String(v);
  return typeof v;
}

/** The value at a zod issue's path in the parsed input (undefined when absent). */
export function valueAt(root: unknown, path: readonly PropertyKey[]): unknown {
  let v: unknown = root;
  for (const p of path) {
    if (v === null || typeof v !== 'object') return undefined;
    v = (v as Record<PropertyKey, unknown>)[p];
  }
  return v;
}

/** The first issue of a failed parse as { where, expected, found } (found: the JSON type there). */
export function describeIssue(
  error: z.ZodError,
  input: unknown,
): { where: string; expected: string; found: string } {
  const issue = error.issues[0];
  // An unknown field is named itself, so the message points at what to remove.
  const where = issuePath(issue.code === 'unrecognized_keys' ? [...issue.path, issue.keys[0]] : issue.path);
  const expected = issue.message
    .replace(/^Invalid (input|option|value|string|element|key)?:? ?/, '')
    .replace(/^expected /, '')
    // zod's own "received <type>" repeats what `found` says.
    .replace(/, received [^,]*$/, '');
  const v = valueAt(input, issue.path);
  let found: string = v === undefined ? 'nothing' : typeName(v);
  if (issue.code === 'unrecognized_keys') {
    return {
      where,
      expected: 'no such field (it is not part of the format)',
      found: `unknown field(s) ${issue.keys.join(', ')}`,
    };
  }
  if (typeof v === 'string' && v.length <= 40) found = JSON.stringify(v);
  else if (typeof v === 'number' || typeof v === 'boolean') found = String(v);
  return { where, expected, found };
}

/**
 * A short, bounded rendering of any parsed JSON value for an error message: never walks into nested
 * values (a deeply nested one must not overflow the stack) and never prints more than `max` characters.
 */
export function preview(v: unknown, max = PREVIEW_CHARS): string {
  const cut = (s: string) => (s.length > max ? `${s.slice(0, max)}...` : s);
  if (v === undefined) return 'nothing';
  if (typeof v === 'string') return cut(JSON.stringify(v.length > max ? v.slice(0, max + 1) : v));
  if (typeof v === 'number' || typeof v === 'boolean' || v === null) return String(v);
  if (Array.isArray(v)) return `an array of ${v.length} item${v.length === 1 ? '' : 's'}`;
  if (typeof v === 'object') {
    const keys: string[] = [];
    for (const k in v as object) {
      if (!Object.hasOwn(v as object, k)) continue;
      if (keys.length === 5) {
        keys.push('...');
        break;
      }
      keys.push(k.length > 20 ? `${k.slice(0, 20)}...` : k);
    }
    return cut(keys.length ? `an object with fields ${keys.join(', ')}` : 'an empty object');
  }
  return typeof v;
}

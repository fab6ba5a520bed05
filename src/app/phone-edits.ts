/**
 * The edits a person makes to a transcription (the phone editor's model, no DOM): move a boundary,
 * relabel a phone and its intensity, split one, with an undo history. Phones stay a gapless
 * tiling of [0, duration]; neighbours that end up with the same label and intensity are merged,
 * as the paper merges runs of one phone.
 */
import type { Phone } from '../core/phonemes.ts';
import type { PhoneSegment } from '../core/types.ts';

/** Shortest phone an edit may leave (s): one analysis frame. */
export const MIN_PHONE_S = 0.008;

const copy = (p: readonly PhoneSegment[]): PhoneSegment[] => p.map((x) => ({ ...x }));

/** Merges neighbours with the same label and intensity. */
export function mergeRuns(phones: readonly PhoneSegment[]): PhoneSegment[] {
  const out: PhoneSegment[] = [];
  for (const p of phones) {
    const last = out[out.length - 1];
    if (last && last.label === p.label && last.intensity === p.intensity) last.end = p.end;
    else out.push({ ...p });
  }
  return out;
}

/** Index of the phone that holds time t (the last one for t at or past the end). */
export function phoneAt(phones: readonly PhoneSegment[], t: number): number {
  for (let i = 0; i < phones.length; i++) if (t < phones[i].end) return i;
  return phones.length - 1;
}

/**
 * The boundary nearest to t within `tolerance` seconds: the index i of the phone it starts
 * (the boundary between i - 1 and i), or -1. The recording's start and end are not boundaries.
 */
export function nearestBoundary(phones: readonly PhoneSegment[], t: number, tolerance: number): number {
  let best = -1;
  let bestD = tolerance;
  for (let i = 1; i < phones.length; i++) {
    const d = Math.abs(phones[i].start - t);
    if (d <= bestD) {
      best = i;
      bestD = d;
    }
  }
  return best;
}

/** Moves the boundary between phones i - 1 and i to t, kept MIN_PHONE_S inside both. */
export function moveBoundary(phones: readonly PhoneSegment[], i: number, t: number): PhoneSegment[] {
  if (i < 1 || i >= phones.length) throw new RangeError(`no boundary before phone ${i}`);
  const out = copy(phones);
  const lo = out[i - 1].start + MIN_PHONE_S;
  const hi = out[i].end - MIN_PHONE_S;
  const x = Math.min(hi, Math.max(lo, t));
  out[i - 1].end = x;
  out[i].start = x;
  return out;
}

/** Relabels phone i (silence has no intensity; a phone that had none gets `low`). */
export function relabel(
  phones: readonly PhoneSegment[],
  i: number,
  label: Phone,
  intensity?: 'low' | 'high',
): PhoneSegment[] {
  const out = copy(phones);
  const p = out[i];
  p.label = label;
  p.intensity = label === 'sil' ? null : (intensity ?? p.intensity ?? 'low');
  return mergeRuns(out);
}

/** Splits phone i at t into two copies (to relabel one part); no-op too near its ends. */
export function splitPhone(phones: readonly PhoneSegment[], i: number, t: number): PhoneSegment[] {
  const p = phones[i];
  if (!(t > p.start + MIN_PHONE_S && t < p.end - MIN_PHONE_S)) return copy(phones);
  const out = copy(phones);
  out.splice(i, 1, { ...p, end: t }, { ...p, start: t });
  return out;
}

/** A bounded undo history of phone lists. */
export class EditHistory {
  private past: PhoneSegment[][] = [];
  constructor(private readonly limit = 200) {}

  /** Remembers the state before an edit. */
  push(before: readonly PhoneSegment[]): void {
    this.past.push(copy(before));
    if (this.past.length > this.limit) this.past.shift();
  }

  /** The state before the last edit, or null when there is nothing to undo. */
  undo(): PhoneSegment[] | null {
    return this.past.pop() ?? null;
  }

  get size(): number {
    return this.past.length;
  }

  clear(): void {
    this.past = [];
  }
}

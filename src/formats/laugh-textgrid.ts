/**
 * The laughter layer over the generic TextGrid: interval tier `phones` (required) holds the
 * pseudo-phoneme labels of ../shared/laughter-facts.md (an empty label is silence), interval tier
 * `intensity` holds `low`/`high` for every non-silent phone (silence has none).
 */
import { FormatError } from '../core/errors.ts';
import { type Intensity, isPhone, PHONE_ALIASES, PHONES, type Phone } from '../core/phonemes.ts';
import type { PhoneSegment } from '../core/types.ts';
import {
  type IntervalTier,
  parseTextGrid,
  type TextGrid,
  type TextGridFormat,
  type TextGridInterval,
  short,
  writeTextGrid,
} from './textgrid.ts';
import { MAX_DURATION_S } from './limits.ts';

export const PHONES_TIER = 'phones';
export const INTENSITY_TIER = 'intensity';

export interface LaughTranscription {
  phones: PhoneSegment[];
  /** Non-fatal remarks: aliased labels, intensity given to silence. */
  warnings: string[];
}

const ALLOWED = `${PHONES.join(', ')} (or empty = sil; aliases ${Object.keys(PHONE_ALIASES).join(', ')})`;

/**
 * The intensity interval under the phone's midpoint (tiers usually share boundaries). Tried at the
 * previous hit and the one after it first, then by binary search over the start times (a parsed tier
 * is contiguous, hence sorted), so aligning whole tiers stays O(n log n) however they line up.
 */
function intensityAt(
  tier: IntervalTier,
  t: number,
  from: number,
  sorted: boolean,
): { index: number; iv: TextGridInterval } | null {
  const ivs = tier.intervals;
  const hit = (k: number) => k >= 0 && k < ivs.length && t >= ivs[k].xmin && t < ivs[k].xmax;
  if (hit(from)) return { index: from, iv: ivs[from] };
  if (hit(from + 1)) return { index: from + 1, iv: ivs[from + 1] };
  if (sorted) {
    // Last interval starting at or before t; an earlier one may still hold t when boundaries overlap
    // by rounding, or when zero-length intervals sit at t.
    let lo = 0;
    let hi = ivs.length - 1;
    let last = -1;
    while (lo <= hi) {
      const mid = (lo + hi) >> 1;
      if (ivs[mid].xmin <= t) {
        last = mid;
        lo = mid + 1;
      } else hi = mid - 1;
    }
    for (let k = Math.max(0, last - 2); k <= last; k++) if (hit(k)) return { index: k, iv: ivs[k] };
    return null;
  }
  for (let k = 0; k < ivs.length; k++) if (hit(k)) return { index: k, iv: ivs[k] };
  return null;
}

/** True when the intervals start in non-decreasing order (always so for a parsed tier). */
function startsSorted(ivs: readonly TextGridInterval[]): boolean {
  for (let k = 1; k < ivs.length; k++) if (ivs[k].xmin < ivs[k - 1].xmin) return false;
  return true;
}

/** Read the laughter transcription of a TextGrid (bytes in any supported encoding, or text). */
export function readLaughTextGrid(input: Uint8Array | string | TextGrid, file: string): LaughTranscription {
  const tg = typeof input === 'string' || input instanceof Uint8Array ? parseTextGrid(input, file) : input;
  const warnings: string[] = [];
  const phonesTier = tg.tiers.find((t) => t.name === PHONES_TIER);
  if (!phonesTier) {
    throw new FormatError(
      file,
      'tiers',
      `an interval tier named "${PHONES_TIER}"`,
      tg.tiers.length ? `tiers ${tg.tiers.map((t) => `"${t.name}"`).join(', ')}` : 'no tiers',
    );
  }
  if (phonesTier.kind !== 'interval') {
    throw new FormatError(file, `tier "${PHONES_TIER}"`, 'an interval tier', 'a point tier');
  }
  const intTier = tg.tiers.find((t) => t.name === INTENSITY_TIER);
  if (intTier && intTier.kind !== 'interval') {
    throw new FormatError(file, `tier "${INTENSITY_TIER}"`, 'an interval tier', 'a point tier');
  }
  const phones: PhoneSegment[] = [];
  let cursor = 0;
  const intSorted = intTier ? startsSorted(intTier.intervals) : true;
  phonesTier.intervals.forEach((iv, k) => {
    // Built only for a message: a long tier would otherwise pay for it on every interval.
    const where = () => `tier "${PHONES_TIER}", interval ${k + 1} (${iv.xmin}-${iv.xmax} s)`;
    const raw = iv.text.trim().toLowerCase();
    let label: Phone;
    if (raw === '') label = 'sil';
    else if (isPhone(raw)) label = raw;
    else if (raw in PHONE_ALIASES) {
      label = PHONE_ALIASES[raw];
      warnings.push(`${file}: ${where()}: label "${iv.text}" read as "${label}"`);
    } else throw new FormatError(file, where(), `one of ${ALLOWED}`, short(iv.text));
    if (iv.xmax > MAX_DURATION_S || iv.xmin < -MAX_DURATION_S) {
      throw new FormatError(
        file,
        where(),
        `times within +-${MAX_DURATION_S} s (input limit)`,
        `${iv.xmin}-${iv.xmax} s`,
      );
    }
    if (iv.xmax <= iv.xmin) {
      warnings.push(`${file}: ${where()}: zero-length interval skipped`);
      return;
    }
    let intensity: Intensity | null = null;
    const hit = intTier ? intensityAt(intTier, (iv.xmin + iv.xmax) / 2, cursor, intSorted) : null;
    if (hit) cursor = hit.index;
    const intLabel = hit ? hit.iv.text.trim().toLowerCase() : '';
    if (intLabel !== '' && intLabel !== 'low' && intLabel !== 'high') {
      throw new FormatError(
        file,
        `tier "${INTENSITY_TIER}", interval ${hit!.index + 1} (${hit!.iv.xmin}-${hit!.iv.xmax} s)`,
        '"low", "high" or empty',
        short(hit!.iv.text),
      );
    }
    if (label === 'sil') {
      if (intLabel !== '') warnings.push(`${file}: ${where()}: intensity "${intLabel}" on silence ignored`);
    } else {
      if (intLabel === '') {
        throw new FormatError(
          file,
          where(),
          `an intensity ("low" or "high") for phone "${label}" in tier "${INTENSITY_TIER}"`,
          intTier ? 'none' : `no tier "${INTENSITY_TIER}"`,
        );
      }
      intensity = intLabel as Intensity;
    }
    phones.push({ label, intensity, start: iv.xmin, end: iv.xmax });
  });
  return { phones, warnings };
}

/** The TextGrid of a transcription: gaps (and the lead-in before the first phone) become silence. */
export function laughTextGrid(phones: readonly PhoneSegment[], options: { xmax?: number } = {}): TextGrid {
  const sorted = [...phones].sort((a, b) => a.start - b.start);
  const last = sorted.length ? sorted[sorted.length - 1].end : 0;
  const xmax = Math.max(options.xmax ?? last, last);
  const ph: TextGridInterval[] = [];
  const it: TextGridInterval[] = [];
  let t = 0;
  for (const p of sorted) {
    if (p.end <= p.start) continue;
    const start = Math.max(p.start, t);
    if (start > t) {
      ph.push({ xmin: t, xmax: start, text: 'sil' });
      it.push({ xmin: t, xmax: start, text: '' });
    }
    if (p.end <= start) continue;
    ph.push({ xmin: start, xmax: p.end, text: p.label });
    it.push({ xmin: start, xmax: p.end, text: p.label === 'sil' ? '' : (p.intensity ?? 'low') });
    t = p.end;
  }
  if (xmax > t || ph.length === 0) {
    ph.push({ xmin: t, xmax: Math.max(xmax, t), text: 'sil' });
    it.push({ xmin: t, xmax: Math.max(xmax, t), text: '' });
  }
  return {
    xmin: 0,
    xmax,
    tiers: [
      { kind: 'interval', name: PHONES_TIER, xmin: 0, xmax, intervals: ph },
      { kind: 'interval', name: INTENSITY_TIER, xmin: 0, xmax, intervals: it },
    ],
  };
}

/** Write a transcription as a TextGrid (long format by default). `xmax` extends it to the audio's end. */
export function writeLaughTextGrid(
  phones: readonly PhoneSegment[],
  options: { format?: TextGridFormat; xmax?: number } = {},
): string {
  return writeTextGrid(laughTextGrid(phones, options), { format: options.format });
}

/**
 * The bout structure of a transcription, one definition for the planner's training, its plans and the
 * report that compares them with a corpus and with the real AVLaughterCycle laughs: runs of one label
 * are merged, a silence at least `pauseThresholdS` long separates two bouts, and a bout spans from its
 * first to its last non-silent phone.
 */
import type { PhoneSegment } from '../core/types.ts';

/** Adjacent segments of one label merged; the merged intensity is the duration-weighted majority. */
export function mergeRuns(phones: readonly PhoneSegment[]): PhoneSegment[] {
  const out: PhoneSegment[] = [];
  let highTime = 0;
  let lowTime = 0;
  const close = () => {
    const last = out[out.length - 1];
    if (last && last.label !== 'sil') last.intensity = highTime > lowTime ? 'high' : 'low';
  };
  for (const p of [...phones].sort((a, b) => a.start - b.start)) {
    if (p.end <= p.start) continue;
    const last = out[out.length - 1];
    const d = p.end - p.start;
    if (last && last.label === p.label && Math.abs(last.end - p.start) < 1e-9) {
      last.end = p.end;
    } else {
      close();
      out.push({ ...p });
      highTime = 0;
      lowTime = 0;
    }
    if (p.intensity === 'high') highTime += d;
    else lowTime += d;
  }
  close();
  return out;
}

export interface BoutStructure {
  /** Bouts as [start, end] of their non-silent phones (s). */
  bouts: { start: number; end: number; phones: number }[];
  /** Silences strictly between the first and the last non-silent phone (s). */
  innerSilences: number[];
}

export function boutStructure(phones: readonly PhoneSegment[], pauseThresholdS: number): BoutStructure {
  const runs = mergeRuns(phones);
  const bouts: BoutStructure['bouts'] = [];
  const innerSilences: number[] = [];
  const first = runs.findIndex((p) => p.label !== 'sil');
  if (first < 0) return { bouts, innerSilences };
  let last = runs.length - 1;
  while (runs[last].label === 'sil') last--;
  let current: BoutStructure['bouts'][number] | null = null;
  for (let i = first; i <= last; i++) {
    const p = runs[i];
    if (p.label === 'sil') {
      innerSilences.push(p.end - p.start);
      if (p.end - p.start >= pauseThresholdS) current = null;
      continue;
    }
    if (!current) {
      current = { start: p.start, end: p.end, phones: 0 };
      bouts.push(current);
    }
    current.end = p.end;
    current.phones++;
  }
  return { bouts, innerSilences };
}

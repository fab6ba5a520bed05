import { describe, expect, it } from 'vitest';
import {
  EditHistory,
  MIN_PHONE_S,
  mergeRuns,
  moveBoundary,
  nearestBoundary,
  phoneAt,
  relabel,
  splitPhone,
} from '../../src/app/phone-edits.ts';
import type { PhoneSegment } from '../../src/core/types.ts';

const P: PhoneSegment[] = [
  { label: 'sil', intensity: null, start: 0, end: 0.2 },
  { label: 'fricative', intensity: 'low', start: 0.2, end: 0.3 },
  { label: 'a', intensity: 'high', start: 0.3, end: 0.45 },
  { label: 'sil', intensity: null, start: 0.45, end: 1 },
];

describe('phone edits', () => {
  it('moves a boundary inside its neighbours, never past them', () => {
    const m = moveBoundary(P, 2, 0.33);
    expect(m[1].end).toBe(0.33);
    expect(m[2].start).toBe(0.33);
    expect(P[2].start).toBe(0.3);
    expect(moveBoundary(P, 2, 5)[2].start).toBeCloseTo(0.45 - MIN_PHONE_S, 12);
    expect(moveBoundary(P, 2, -5)[1].end).toBeCloseTo(0.2 + MIN_PHONE_S, 12);
    expect(() => moveBoundary(P, 0, 0.1)).toThrow(RangeError);
  });

  it('relabels with the intensity rules and merges equal neighbours', () => {
    const s = relabel(P, 2, 'sil');
    expect(s.map((p) => p.label)).toEqual(['sil', 'fricative', 'sil']);
    expect(s[2]).toEqual({ label: 'sil', intensity: null, start: 0.3, end: 1 });
    const v = relabel(P, 0, 'ne');
    expect(v[0].intensity).toBe('low');
    expect(relabel(P, 1, 'a', 'high').map((p) => p.label)).toEqual(['sil', 'a', 'sil']);
    expect(mergeRuns(P)).toEqual(P);
  });

  it('finds phones and boundaries, splits, and undoes in order', () => {
    expect(phoneAt(P, 0.25)).toBe(1);
    expect(phoneAt(P, 9)).toBe(3);
    expect(nearestBoundary(P, 0.305, 0.01)).toBe(2);
    expect(nearestBoundary(P, 0.0, 0.01)).toBe(-1);
    const sp = splitPhone(P, 3, 0.7);
    expect(sp.length).toBe(5);
    expect(sp[3].end).toBe(0.7);
    expect(sp[4].start).toBe(0.7);
    expect(splitPhone(P, 1, 0.2001).length).toBe(4);
    const h = new EditHistory(2);
    h.push(P);
    h.push(sp);
    h.push(relabel(P, 1, 'e'));
    expect(h.size).toBe(2);
    expect(h.undo()?.[1].label).toBe('e');
    expect(h.undo()?.length).toBe(5);
    expect(h.undo()).toBeNull();
  });
});

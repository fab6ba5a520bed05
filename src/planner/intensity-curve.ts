/**
 * The intensity a laugh is planned at: one number in [0, 1] for the whole laugh, or a curve of
 * points { t (s from the laugh's start), value in [0, 1] }, linear between points and held beyond them.
 * 0 plans like the quietest training bouts of a speaker, 1 like the loudest (train-planner.ts ranks).
 */
import { FormatError } from '../core/errors.ts';

export type IntensityPoint = { t: number; value: number };
export type IntensityInput = number | readonly IntensityPoint[];

/** Checks an intensity input; throws FormatError naming `where` in `source` otherwise. */
export function validateIntensity(intensity: unknown, source: string, where: string): IntensityInput {
  const inUnit = (v: unknown) => typeof v === 'number' && Number.isFinite(v) && v >= 0 && v <= 1;
  if (typeof intensity === 'number') {
    if (!inUnit(intensity)) throw new FormatError(source, where, 'a number from 0 to 1', String(intensity));
    return intensity;
  }
  if (!Array.isArray(intensity) || intensity.length === 0)
    throw new FormatError(
      source,
      where,
      'a number from 0 to 1 or a non-empty array of { t, value }',
      typeof intensity,
    );
  let prev = Number.NEGATIVE_INFINITY;
  intensity.forEach((p: unknown, i) => {
    const q = p as Partial<IntensityPoint> | null;
    if (q === null || typeof q !== 'object' || typeof q.t !== 'number' || !Number.isFinite(q.t) || q.t < 0)
      throw new FormatError(source, `${where}[${i}].t`, 'a time in seconds >= 0', String(q?.t));
    if (q.t <= prev) throw new FormatError(source, `${where}[${i}].t`, `a time after ${prev}`, String(q.t));
    if (!inUnit(q.value))
      throw new FormatError(source, `${where}[${i}].value`, 'a number from 0 to 1', String(q.value));
    prev = q.t;
  });
  return intensity as IntensityPoint[];
}

/** The intensity at time t. */
export function intensityAt(intensity: IntensityInput, t: number): number {
  if (typeof intensity === 'number') return intensity;
  const pts = intensity;
  if (t <= pts[0].t) return pts[0].value;
  for (let i = 1; i < pts.length; i++)
    if (t <= pts[i].t) {
      const a = pts[i - 1];
      const b = pts[i];
      return a.value + ((t - a.t) / (b.t - a.t)) * (b.value - a.value);
    }
  return pts[pts.length - 1].value;
}

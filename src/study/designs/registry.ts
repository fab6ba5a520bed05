/**
 * The registry of study designs. The built-in designs register in designs/index.ts; a test or a user
 * module may register its own with registerDesign (nothing else in the kit needs to change).
 */
import type { StudyDesign } from './design.ts';

const designs = new Map<string, StudyDesign>();

export function registerDesign<R>(d: StudyDesign<R>): StudyDesign<R> {
  if (!/^[A-Za-z0-9_-]{1,32}$/.test(d.id))
    throw new RangeError(`study design id "${d.id}": expected letters, digits, _ or - (1-32)`);
  const had = designs.get(d.id);
  if (had && had !== d) throw new RangeError(`study design "${d.id}" is already registered`);
  if (d.conditions.length < 1 || d.stimuliPerTrial < 1)
    throw new RangeError(
      `study design "${d.id}": expected at least one condition and one stimulus per trial`,
    );
  designs.set(d.id, d as StudyDesign);
  return d;
}

export function unregisterDesign(id: string): void {
  designs.delete(id);
}

export const designIds = (): string[] => [...designs.keys()];

export const findDesign = (id: string): StudyDesign | undefined => designs.get(id);

export function getDesign(id: string): StudyDesign {
  const d = designs.get(id);
  if (!d) throw new RangeError(`unknown study design "${id}" (registered: ${designIds().join(', ')})`);
  return d;
}

/**
 * All parameters of the simulated corpus, in one JSON-serialisable object: corpus.json stores it
 * whole, and any part can be overridden (deep merge) from the CLI's --params file.
 */
import { FormatError } from '../../core/errors.ts';
import { DEFAULT_STRUCTURE, type StructureParams } from './laugh-structure.ts';
import { DEFAULT_MOTION, type MotionParams } from './motion-sim.ts';
import { DEFAULT_RESPIRATION, type RespirationParams } from './respiration.ts';
import { DEFAULT_SUBJECTS, type SubjectStyle } from './subjects.ts';
import { DEFAULT_SYNTH, type SynthParams } from './voice-synth.ts';

export const GENERATOR_NAME = 'laughmotion-laugh-simulator';
export const GENERATOR_VERSION = '2.0.0';

export interface SimulatorParams {
  seed: number;
  /** The named style (styles.ts) these parameters started from. */
  style: string;
  subjects: SubjectStyle[];
  structure: StructureParams;
  respiration: RespirationParams;
  synth: SynthParams;
  motion: MotionParams;
}

export function defaultParams(seed = 1): SimulatorParams {
  return structuredClone({
    seed,
    style: 'default',
    subjects: DEFAULT_SUBJECTS as SubjectStyle[],
    structure: DEFAULT_STRUCTURE,
    respiration: DEFAULT_RESPIRATION,
    synth: DEFAULT_SYNTH,
    motion: DEFAULT_MOTION,
  });
}

type Json = null | boolean | number | string | Json[] | { [k: string]: Json };

/** Deep merge of plain objects; arrays of subjects merge by `id`, other arrays are replaced. */
export function mergeParams(base: SimulatorParams, override: unknown): SimulatorParams {
  const merge = (a: Json, b: Json): Json => {
    if (Array.isArray(a) && Array.isArray(b)) {
      if (a.every((x) => x && typeof x === 'object' && 'id' in x)) {
        return a.map((x) => {
          const o = b.find(
            (y) =>
              y && typeof y === 'object' && !Array.isArray(y) && 'id' in y && y.id === (x as { id: Json }).id,
          );
          return o === undefined ? x : merge(x, o);
        });
      }
      return b;
    }
    if (a && b && typeof a === 'object' && typeof b === 'object' && !Array.isArray(a) && !Array.isArray(b)) {
      const out: { [k: string]: Json } = { ...a };
      for (const [k, v] of Object.entries(b)) out[k] = k in a ? merge(a[k], v) : v;
      return out;
    }
    return b;
  };
  return merge(base as unknown as Json, override as Json) as unknown as SimulatorParams;
}

/**
 * Check merged parameters against the shape of the defaults: every number finite, same types, no
 * unknown keys (a typo in an override must not pass silently). New subjects are checked against the
 * first default subject. Throws FormatError naming the JSON path.
 */
export function validateParams(params: SimulatorParams, file = '<params>'): void {
  const defaults = defaultParams(params.seed);
  const subjectShape = defaults.subjects[0] as unknown as Json;
  const check = (value: unknown, shape: Json, where: string): void => {
    if (typeof shape === 'number') {
      if (typeof value !== 'number' || !Number.isFinite(value)) {
        throw new FormatError(file, where, 'a finite number', JSON.stringify(value));
      }
    } else if (typeof shape === 'string' || typeof shape === 'boolean') {
      if (typeof value !== typeof shape)
        throw new FormatError(file, where, `a ${typeof shape}`, JSON.stringify(value));
    } else if (Array.isArray(shape)) {
      if (!Array.isArray(value)) throw new FormatError(file, where, 'an array', JSON.stringify(value));
      value.forEach((v, i) => {
        check(
          v,
          where === '$.subjects' ? subjectShape : shape[Math.min(i, shape.length - 1)],
          `${where}[${i}]`,
        );
      });
    } else if (shape && typeof shape === 'object') {
      if (!value || typeof value !== 'object' || Array.isArray(value)) {
        throw new FormatError(file, where, 'an object', JSON.stringify(value));
      }
      const v = value as Record<string, unknown>;
      // Open-ended maps (vowel weights, formant table) may hold any key with the same kind of value.
      const open = /vowelWeights$|formants$/.test(where);
      const sample = Object.values(shape)[0] as Json;
      for (const k of Object.keys(v)) {
        if (!(k in shape) && !open)
          throw new FormatError(
            file,
            `${where}.${k}`,
            `one of ${Object.keys(shape).join(', ')}`,
            'an unknown key',
          );
      }
      for (const [k, s] of Object.entries(shape)) {
        if (k in v) check(v[k], s, `${where}.${k}`);
        else if (!open) throw new FormatError(file, `${where}.${k}`, 'a value', 'nothing');
      }
      if (open) for (const k of Object.keys(v)) if (!(k in shape)) check(v[k], sample, `${where}.${k}`);
    }
  };
  check(params, defaults as unknown as Json, '$');
  if (params.subjects.length === 0) throw new FormatError(file, '$.subjects', 'at least one subject', 'none');
  params.subjects.forEach((s, i) => {
    for (const v of Object.keys(s.voice.vowelWeights)) {
      if (!['a', 'e', 'ic', 'o'].includes(v)) {
        throw new FormatError(
          file,
          `$.subjects[${i}].voice.vowelWeights.${v}`,
          'a laugh vowel: a, e, ic or o',
          v,
        );
      }
    }
  });
  const ids = new Set(params.subjects.map((s) => s.id));
  if (ids.size !== params.subjects.length)
    throw new FormatError(file, '$.subjects', 'unique subject ids', 'duplicates');
}

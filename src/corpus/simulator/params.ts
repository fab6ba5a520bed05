/**
 * All parameters of the simulated corpus, in one JSON-serialisable object: corpus.json stores it
 * whole, and any part can be overridden (deep merge) from the CLI's --params file.
 */
import { DEFAULT_STRUCTURE, type StructureParams } from './laugh-structure.ts';
import { DEFAULT_MOTION, type MotionParams } from './motion-sim.ts';
import { DEFAULT_RESPIRATION, type RespirationParams } from './respiration.ts';
import { DEFAULT_SUBJECTS, type SubjectStyle } from './subjects.ts';
import { DEFAULT_SYNTH, type SynthParams } from './voice-synth.ts';

export const GENERATOR_NAME = 'laughmotion-laugh-simulator';
export const GENERATOR_VERSION = '1.0.0';

export interface SimulatorParams {
  seed: number;
  subjects: SubjectStyle[];
  structure: StructureParams;
  respiration: RespirationParams;
  synth: SynthParams;
  motion: MotionParams;
}

export function defaultParams(seed = 1): SimulatorParams {
  return structuredClone({
    seed,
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

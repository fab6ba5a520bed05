/**
 * Model kinds: the small hooks each model type gives the shared pipeline (in the spirit of hmmlearn's
 * model classes over one forward-backward core). A bundle's generator entry holds one parameter object
 * per kind under the kind's id (`generators[key][kind.id]`); validation, synthesis, evaluation, the
 * reports and the page's model menu iterate the registry, so a new kind is one file plus its entry in
 * the registry below (or a registerModelKind call from a test or a library user's code).
 */
import type { z } from 'zod';
import { FormatError } from '../../core/errors.ts';
import type { Rng } from '../../core/prng.ts';
import type { LoopChain } from '../model-types.ts';
import { ctplhmmKind } from './ctplhmm.ts';
import { lhmmKind } from './lhmm.ts';
import { tplhmmKind } from './tplhmm.ts';

/** A kind's parameters compiled for synthesis (built once per parameter object by `compile`). */
export interface KindSampler {
  /** State means per stream: the shake curve of stream c is means[c][state]. */
  readonly means: readonly Float64Array[];
  /**
   * Draws the states of frames [a, a + T) of every stream into states[c]. `init` fixes the states at
   * frame a (the previous segment's), null draws them from the start distributions. phi: the audio
   * context, row-major with `stride` values per frame of the whole input (frame t at t * stride), or null.
   */
  sample(
    phi: Float64Array | null,
    stride: number,
    a: number,
    T: number,
    rng: Rng,
    init: Int32Array | null,
    states: Int32Array[],
  ): void;
}

/** Where a kind's structure check runs: the file, the JSON path of the parameters, the bundle's shape. */
export interface CheckContext {
  file: string;
  at: string;
  /** Audio-context features per frame (bundle features.names). */
  featureDim: number;
  streams: number;
}

export interface ModelKind<P = unknown> {
  /** Key in the bundle's generator entries, the CLI's --model value and the page's menu value. */
  readonly id: string;
  /** Short name in tables and figures, e.g. 'CTPLHMM'. */
  readonly label: string;
  /** One line for menus and help, e.g. 'CTPLHMM (coupled, audio-driven)'. */
  readonly description: string;
  /** zod schema of the generator entry's field `id` (include .nullable() / .optional() as the kind needs). */
  readonly schema: z.ZodType<P | null | undefined>;
  /** Every trained generator must have this kind's model (else a FormatError). */
  readonly required: boolean;
  /** When a generator lacks this kind's model: the kind synthesized instead (e.g. CTPLHMM -> TPLHMM). */
  readonly fallback?: string;
  /** Whether the samplers read the audio context phi (LHMM does not). */
  readonly usesContext: boolean;
  /** Which sway chains of a carried bundle (bundle.ts GeneratorEntry.sway) draw the posture with this kind. */
  readonly sway: 'lhmm' | 'tplhmm';
  /** Structure checks the schema cannot express; throws a FormatError naming ctx.at. */
  check?(params: P, ctx: CheckContext): void;
  /** The per-stream chains, for the carried bundles' shared-topology check. */
  chains?(params: P): readonly LoopChain[];
  /** The parameters of a generator entry (default: entry[id]). */
  params?(entry: object): P | null;
  /** Compiled sampler of the parameters (callers cache it per parameter object). */
  compile(params: P): KindSampler;
}

/**
 * The registry, starting with the built-in kinds in the paper's order (LHMM, TPLHMM, CTPLHMM). A plain
 * initializer rather than registration calls at import, so that bundlers (the package declares itself
 * free of side effects) cannot drop it.
 */
const registry = new Map<string, ModelKind<never>>(
  ([lhmmKind, tplhmmKind, ctplhmmKind] as unknown as ModelKind<never>[]).map((k) => [k.id, k]),
);

/** Adds a kind (its id must be new). Registration order is the order of menus, tables and comparisons. */
export function registerModelKind<P>(kind: ModelKind<P>): ModelKind<P> {
  if (registry.has(kind.id)) throw new Error(`model kind '${kind.id}' is already registered`);
  registry.set(kind.id, kind as unknown as ModelKind<never>);
  return kind;
}

const BUILTIN = new Set(registry.keys());

/** Removes a kind registered later (a test's); the built-in kinds stay. */
export function unregisterModelKind(id: string): void {
  if (BUILTIN.has(id)) throw new Error(`model kind '${id}' is built in`);
  registry.delete(id);
}

/** Every registered kind, in registration order. */
export function modelKinds(): readonly ModelKind<unknown>[] {
  return [...registry.values()] as unknown as ModelKind<unknown>[];
}

/** The ids of every registered kind, in registration order. */
export function modelKindIds(): string[] {
  return [...registry.keys()];
}

/** The kind with this id; a FormatError naming `where` and the registered ids otherwise. */
export function modelKind(id: string, file = 'options', where = 'model'): ModelKind<unknown> {
  const k = registry.get(id);
  if (!k) throw new FormatError(file, where, modelKindIds().join(' | '), String(id));
  return k as unknown as ModelKind<unknown>;
}

/** The kind's parameters in a generator entry, or null. */
export function kindParams(kind: ModelKind<unknown>, entry: object): unknown {
  if (kind.params) return kind.params(entry);
  return (entry as Record<string, unknown>)[kind.id] ?? null;
}

const compiled = new WeakMap<object, KindSampler>();

/** kind.compile(params), once per parameter object. */
export function compiledSampler(kind: ModelKind<unknown>, params: object): KindSampler {
  let s = compiled.get(params);
  if (!s) {
    s = kind.compile(params);
    compiled.set(params, s);
  }
  return s;
}

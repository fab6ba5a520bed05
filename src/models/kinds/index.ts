/** Model kinds (model-kind.ts): the interface, the registry and the built-in kinds. */
export const BUILTIN_MODEL_KINDS = ['lhmm', 'tplhmm', 'ctplhmm'] as const;
export type BuiltinModelKind = (typeof BUILTIN_MODEL_KINDS)[number];

export { ctplhmmKind } from './ctplhmm.ts';
export { lhmmKind } from './lhmm.ts';
export {
  type CheckContext,
  compiledSampler,
  type KindSampler,
  kindParams,
  type ModelKind,
  modelKind,
  modelKindIds,
  modelKinds,
  registerModelKind,
  unregisterModelKind,
} from './model-kind.ts';
export { tplhmmKind } from './tplhmm.ts';

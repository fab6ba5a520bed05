/** laughmotion: the core library (no DOM, no three.js). */
export * from './core/streams.ts';
export * from './core/phonemes.ts';
export * from './core/types.ts';
export * from './core/errors.ts';
export { Rng } from './core/prng.ts';
export { extractFeatures, mixToMono } from './analysis/features.ts';

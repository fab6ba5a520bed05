/** Moved to node/corpus-reader.ts (Node-only); this re-export serves importers not yet pointed there. */
export * from './node/corpus-reader.ts';

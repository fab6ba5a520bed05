/** Moved to node/plot.ts (Node-only); this re-export serves importers not yet pointed there. */
export * from './node/plot.ts';

/** The feature cache is content-addressed: corpora whose episodes share names keep separate entries. */
import { mkdtempSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { afterAll, expect, it } from 'vitest';
import type { Episode } from '../../src/core/types.ts';
import { FeatureCache } from '../../src/models/node/feature-cache.ts';

const root = mkdtempSync(path.join(os.tmpdir(), 'laughmotion-cache-'));
afterAll(() => rmSync(root, { recursive: true, force: true }));

function episode(level: number): Episode {
  return {
    subject: 's1',
    id: 'ep001',
    audio: { sampleRate: 16000, channels: [new Float32Array(160).fill(level)] },
    phones: [],
    motion: { fps: 125, streams: [] },
  };
}

const features = (x: number) => ({
  fps: 125,
  pitchHz: Float64Array.of(x, 0),
  energyDb: Float64Array.of(-x, 40),
});

it('keeps one entry per audio, whatever the episode is called', () => {
  const cache = new FeatureCache(root);
  const a = episode(0.1);
  const b = episode(0.2); // same subject and id, other audio (another corpus)
  expect(cache.get(a)).toBeNull();
  cache.set(a, features(100));
  cache.set(b, features(200));
  expect(cache.get(a)?.pitchHz[0]).toBe(100);
  expect(cache.get(b)?.pitchHz[0]).toBe(200);
  // The same audio under another name shares the entry; a new cache object reads it from disk.
  expect(new FeatureCache(root).get({ ...episode(0.1), subject: 's3', id: 'x' })?.energyDb[0]).toBe(-100);
});

/**
 * Cross-check of the BVH reading against three.js's own BVHLoader (an independent implementation of
 * the channel-order semantics): compose the loader's per-joint quaternions along the chains and
 * decompose with three's Euler 'YXZ'. Tests may use three; the core may not.
 */
import { readFileSync } from 'node:fs';
import { Euler, Quaternion, type QuaternionKeyframeTrack } from 'three';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';
import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import type { Motion } from '../../src/core/types.ts';
import { parseBvh, writeBvh } from '../../src/formats/bvh.ts';
import { bvhToMotion, motionToBvh } from '../../src/formats/bvh-motion.ts';

const D = 180 / Math.PI;

function threeAngles(text: string, torsoChain: string[], headChain: string[]): number[][] {
  const { clip } = new BVHLoader().parse(text);
  const track = (name: string) =>
    clip.tracks.find((t) => t.name === `${name}.quaternion`) as QuaternionKeyframeTrack;
  const frames = track(torsoChain[0]).times.length;
  const out: number[][] = [];
  const chain = (names: string[], f: number) => {
    const q = new Quaternion();
    for (const n of names) {
      const v = track(n).values;
      q.multiply(new Quaternion(v[4 * f], v[4 * f + 1], v[4 * f + 2], v[4 * f + 3]));
    }
    return new Euler().setFromQuaternion(q, 'YXZ');
  };
  for (let f = 0; f < frames; f++) {
    const h = chain(headChain, f);
    const t = chain(torsoChain, f);
    out.push([h.x * D, h.y * D, h.z * D, t.x * D, t.y * D, t.z * D]);
  }
  return out;
}

function expectSame(m: Motion, ref: number[][], tol: number): void {
  expect(m.streams[0].length).toBe(ref.length);
  for (let f = 0; f < ref.length; f++)
    for (let s = 0; s < 6; s++) expect(Math.abs(m.streams[s][f] - ref[f][s])).toBeLessThan(tol);
}

describe('BVH mapping agrees with three.js BVHLoader', () => {
  it('the Mixamo fixture (ZXY channels)', () => {
    const text = readFileSync('tests/fixtures/formats/mixamo-laugh.bvh', 'utf8');
    const ref = threeAngles(
      text,
      ['mixamorig:Spine', 'mixamorig:Spine1', 'mixamorig:Spine2'],
      ['mixamorig:Neck', 'mixamorig:Head'],
    );
    expectSame(bvhToMotion(parseBvh(text, 'm.bvh')), ref, 1e-4); // three's tracks are Float32
  });
  for (const order of ['ZXY', 'XYZ', 'YZX'] as const) {
    it(`random rotations written with ${order} channels`, () => {
      const rng = new Rng(`three-${order}`);
      const motion: Motion = {
        fps: 125,
        streams: Array.from({ length: 6 }, (_, s) =>
          Float64Array.from({ length: 40 }, () => rng.uniform(-60, 60) * (s % 3 ? 2 : 1)),
        ),
      };
      const text = writeBvh(motionToBvh(motion, { order }), { digits: 10 });
      const ref = threeAngles(text, ['Spine'], ['Neck', 'Head']);
      // three stores quaternions as Float32 in its tracks: agreement to ~1e-4 degree
      expectSame(bvhToMotion(parseBvh(text, 'r.bvh')), ref, 2e-3);
      expectSame(motion, ref, 2e-3);
    });
  }
});

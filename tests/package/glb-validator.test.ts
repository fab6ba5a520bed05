/**
 * The GLB laughmotion/three (and the demo's glTF export) writes passes the Khronos glTF validator
 * with no errors and no warnings: no joint listed where its weight is zero, skinned meshes as root nodes.
 */
import { describe, expect, it } from 'vitest';
// @ts-expect-error: gltf-validator ships no type declarations.
import validator from 'gltf-validator';
import { laughToGlb } from '../../src/three/index.ts';

describe('GLB export', () => {
  it('validates with no errors or warnings', async () => {
    const n = 250;
    const motion = {
      fps: 125,
      streams: Array.from({ length: 6 }, (_, s) =>
        Float64Array.from({ length: n }, (_, i) => 5 * Math.sin(i / 20 + s)),
      ),
    };
    const face = {
      fps: 60,
      names: ['jawOpen'],
      values: [Float32Array.from({ length: 120 }, (_, i) => (i % 20) / 20)],
    };
    const glb = await laughToGlb({ motion, face } as Parameters<typeof laughToGlb>[0]);
    const report = await validator.validateBytes(glb);
    const codes = (report.issues.messages as { code: string; severity: number }[])
      .filter((m) => m.severity <= 1)
      .map((m) => m.code);
    expect(report.issues.numErrors).toBe(0);
    expect([...new Set(codes)]).toEqual([]);
    expect(report.issues.numWarnings).toBe(0);
    // The file holds the skinned character and the laugh.
    expect(report.info.animationCount).toBe(1);
    expect(report.info.hasSkins).toBe(true);
    expect(report.info.hasMorphTargets).toBe(true);
  });
});

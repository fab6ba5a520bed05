import * as THREE from 'three';
import { describe, expect, it } from 'vitest';
import { buildCharacter } from '../../src/render/character.ts';
import { buildLaughClip } from '../../src/render/clip.ts';
import { INBETWEEN_SUFFIX, rigFromObject } from '../../src/render/rig.ts';

/** Least-squares sphere through points: |p|^2 = 2 c.p + k. */
function fitSphere(pts: THREE.Vector3[]): { c: THREE.Vector3; r: number } {
  const A = Array.from({ length: 4 }, () => new Float64Array(4));
  const b = new Float64Array(4);
  for (const p of pts) {
    const row = [2 * p.x, 2 * p.y, 2 * p.z, 1];
    const y = p.lengthSq();
    for (let i = 0; i < 4; i++) {
      b[i] += row[i] * y;
      for (let j = 0; j < 4; j++) A[i][j] += row[i] * row[j];
    }
  }
  // Gaussian elimination (4x4, well conditioned for points spread over a cap).
  for (let i = 0; i < 4; i++)
    for (let k = i + 1; k < 4; k++) {
      const f = A[k][i] / A[i][i];
      for (let j = i; j < 4; j++) A[k][j] -= f * A[i][j];
      b[k] -= f * b[i];
    }
  const x = new Float64Array(4);
  for (let i = 3; i >= 0; i--) {
    let s = b[i];
    for (let j = i + 1; j < 4; j++) s -= A[i][j] * x[j];
    x[i] = s / A[i][i];
  }
  const c = new THREE.Vector3(x[0], x[1], x[2]);
  return { c, r: Math.sqrt(x[3] + c.lengthSq()) };
}

const median = (a: number[]) => [...a].sort((p, q) => p - q)[Math.floor(a.length / 2)];

describe('blink in-between corrective', () => {
  const ch = buildCharacter();
  const geo = ch.face.geometry;
  const dict = ch.face.morphTargetDictionary!;
  const base = geo.getAttribute('position');
  const morphs = geo.morphAttributes.position ?? [];
  const full = morphs[dict.eyeBlinkLeft];
  const mid = morphs[dict[`eyeBlinkLeft${INBETWEEN_SUFFIX}`]];

  // The upper-lid vertices: those the blink moves (the lash ring moves too, but is few and close).
  const moving: number[] = [];
  for (let i = 0; i < base.count; i++)
    if (Math.abs(full.getX(i)) + Math.abs(full.getY(i)) + Math.abs(full.getZ(i)) > 1e-5) moving.push(i);
  const at = (i: number, w: number, corrected: boolean) =>
    new THREE.Vector3(base.getX(i), base.getY(i), base.getZ(i))
      .addScaledVector(new THREE.Vector3(full.getX(i), full.getY(i), full.getZ(i)), w)
      .addScaledVector(
        new THREE.Vector3(mid.getX(i), mid.getY(i), mid.getZ(i)),
        corrected ? 4 * w * (1 - w) : 0,
      );
  const lid = fitSphere(moving.flatMap((i) => [at(i, 0, true), at(i, 1, true)]));

  it('keeps the sweeping lid on its sphere half-way (the straight path cuts into the eyeball)', () => {
    expect(moving.length).toBeGreaterThan(100);
    for (const w of [0.25, 0.5, 0.75]) {
      const ratio = median(moving.map((i) => at(i, w, true).distanceTo(lid.c) / lid.r));
      expect(ratio, `w = ${w}`).toBeGreaterThan(0.98);
      expect(ratio, `w = ${w}`).toBeLessThan(1.02);
    }
    // Without the corrective the edge of the lid sinks by about a quarter of the radius.
    const sunk = Math.min(...moving.map((i) => at(i, 0.5, false).distanceTo(lid.c) / lid.r));
    expect(sunk).toBeLessThan(0.85);
  });

  it('is driven by the blink weight as 4 w (1 - w) in the clip', () => {
    const rig = rigFromObject(ch.root);
    const b = rig.face.find((f) => f.shape === 'eyeBlinkLeft' && f.inbetween);
    expect(b?.track).toContain(`eyeBlinkLeft${INBETWEEN_SUFFIX}`);
    const motion = { fps: 125, streams: Array.from({ length: 6 }, () => new Float64Array(125)) };
    const values = [0, 0.25, 0.5, 0.75, 1];
    const face = { fps: 4, names: ['eyeBlinkLeft' as const], values: [Float32Array.from(values)] };
    const clip = buildLaughClip(motion, face, rig, { fps: 4 });
    const track = clip.tracks.find((t) => t.name === b!.track)!;
    const plain = clip.tracks.find((t) => t.name.endsWith('[eyeBlinkLeft]'))!;
    for (let k = 0; k < values.length; k++) {
      expect(plain.values[k]).toBeCloseTo(values[k], 6);
      expect(track.values[k]).toBeCloseTo(4 * values[k] * (1 - values[k]), 6);
    }
  });
});

import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import {
  applyToVector,
  axisRotation,
  EULER_ORDERS,
  eulerToMatrix,
  matrixToEuler,
  matrixToQuat,
  multiply,
  quatFromAxisAngle,
  quatMultiply,
  quatToMatrix,
  rotateLocal,
} from '../../src/formats/rotation.ts';

const close = (a: ArrayLike<number>, b: ArrayLike<number>, tol = 1e-12) => {
  expect(a.length).toBe(b.length);
  for (let i = 0; i < a.length; i++) expect(Math.abs(a[i] - b[i])).toBeLessThanOrEqual(tol);
};
const S = Math.SQRT1_2;

describe('rotation basics, against hand-computed values', () => {
  it('axis rotations follow the corpus convention (Y up, faces +Z)', () => {
    // +pitch (X) tips the up vector forward (+Z); +yaw (Y) turns forward to the character's left (+X);
    // +roll (Z) tilts the up vector to the character's right (-X).
    close(applyToVector(axisRotation('X', 90), [0, 1, 0]), [0, 0, 1]);
    close(applyToVector(axisRotation('Y', 90), [0, 0, 1]), [1, 0, 0]);
    close(applyToVector(axisRotation('Z', 90), [0, 1, 0]), [-1, 0, 0]);
    close(applyToVector(axisRotation('X', 30), [0, 1, 0]), [0, Math.sqrt(3) / 2, 0.5]);
  });
  it('Euler YXZ = Ry Rx Rz, worked out by hand for y = 45, x = 30, z = 0', () => {
    // Ry(45) Rx(30) = [c, s s', s c'; 0, c', -s'; -s, c s', c c'] with c = s = sqrt(1/2), c' = sqrt(3)/2, s' = 1/2.
    const c3 = Math.sqrt(3) / 2;
    close(eulerToMatrix({ x: 30, y: 45, z: 0 }, 'YXZ'), [S, S / 2, S * c3, 0, c3, -0.5, -S, S / 2, S * c3]);
    close(
      eulerToMatrix({ x: 30, y: 45, z: 0 }, 'YXZ'),
      multiply(axisRotation('Y', 45), axisRotation('X', 30)),
    );
  });
  it('rotateLocal right-multiplies by an axis rotation', () => {
    const m = multiply(axisRotation('Y', 33), axisRotation('Z', -12));
    for (const axis of ['X', 'Y', 'Z'] as const) {
      close(rotateLocal(Float64Array.from(m), axis, 27), multiply(m, axisRotation(axis, 27)), 1e-15);
    }
  });
  it('decomposes Rz(a) Rx(b) in YXZ by the closed form', () => {
    // Rz(a)Rx(b) = [ca, -sa cb, sa sb; sa, ca cb, -ca sb; 0, sb, cb]
    // => x = asin(ca sb), y = atan2(sa sb, cb), z = atan2(sa, ca cb)
    const a = (10 * Math.PI) / 180;
    const b = (25 * Math.PI) / 180;
    const e = matrixToEuler(multiply(axisRotation('Z', 10), axisRotation('X', 25)), 'YXZ');
    const d = 180 / Math.PI;
    expect(e.x).toBeCloseTo(Math.asin(Math.cos(a) * Math.sin(b)) * d, 12);
    expect(e.y).toBeCloseTo(Math.atan2(Math.sin(a) * Math.sin(b), Math.cos(b)) * d, 12);
    expect(e.z).toBeCloseTo(Math.atan2(Math.sin(a), Math.cos(a) * Math.cos(b)) * d, 12);
  });
  it('every order decomposes its own matrix back to the angles', () => {
    const rng = new Rng('euler');
    for (const order of EULER_ORDERS) {
      const mid = order[1].toLowerCase() as 'x' | 'y' | 'z';
      for (let i = 0; i < 200; i++) {
        const ang = { x: rng.uniform(-179, 179), y: rng.uniform(-179, 179), z: rng.uniform(-179, 179) };
        ang[mid] = rng.uniform(-89, 89);
        const back = matrixToEuler(eulerToMatrix(ang, order), order);
        expect(Math.abs(back.x - ang.x) + Math.abs(back.y - ang.y) + Math.abs(back.z - ang.z)).toBeLessThan(
          1e-9,
        );
      }
    }
  });
  it('gimbal lock: the last angle is zero and the matrix is preserved', () => {
    const m = eulerToMatrix({ x: 90, y: 20, z: 30 }, 'YXZ');
    const e = matrixToEuler(m, 'YXZ');
    expect(e.z).toBe(0);
    expect(e.x).toBeCloseTo(90, 5);
    close(eulerToMatrix(e, 'YXZ'), m, 1e-6);
  });
  it('quaternions agree with matrices', () => {
    close(quatFromAxisAngle('Z', 90), [S, 0, 0, S]);
    close(quatToMatrix(quatFromAxisAngle('X', 37)), axisRotation('X', 37));
    const q = quatMultiply(quatFromAxisAngle('Y', 40), quatFromAxisAngle('X', -25));
    close(quatToMatrix(q), multiply(axisRotation('Y', 40), axisRotation('X', -25)));
    close(matrixToQuat(quatToMatrix(q)), q);
    // branches of Shepperd's method: rotations by nearly 180 degrees about each axis
    for (const axis of ['X', 'Y', 'Z'] as const) {
      const r = quatFromAxisAngle(axis, 179);
      close(matrixToQuat(quatToMatrix(r)), r, 1e-12);
    }
  });
});

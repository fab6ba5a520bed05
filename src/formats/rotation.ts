/**
 * Small rotation toolkit for the motion formats (the core must not depend on three.js).
 *
 * Right-handed axes, column vectors (v' = M v), 3x3 matrices stored row-major in a Float64Array(9).
 * An Euler order names the rotations in the order their matrices are multiplied: order 'YXZ' is
 * M = Ry(y) Rx(x) Rz(z), the same meaning as three.js Euler orders and as BVH channel lists
 * ("Yrotation Xrotation Zrotation"). Angles in degrees at the API, radians inside.
 */

export type Mat3 = Float64Array;
export type Axis = 'X' | 'Y' | 'Z';
export type EulerOrder = 'XYZ' | 'XZY' | 'YXZ' | 'YZX' | 'ZXY' | 'ZYX';
export const EULER_ORDERS: readonly EulerOrder[] = ['XYZ', 'XZY', 'YXZ', 'YZX', 'ZXY', 'ZYX'];
/** Angles about X, Y, Z (degrees), whatever the order. */
export interface EulerAngles {
  x: number;
  y: number;
  z: number;
}

const DEG = Math.PI / 180;

export function identity(): Mat3 {
  return Float64Array.of(1, 0, 0, 0, 1, 0, 0, 0, 1);
}

/** Rotation by `deg` degrees about one axis (counter-clockwise looking down the axis). */
export function axisRotation(axis: Axis, deg: number): Mat3 {
  const a = deg * DEG;
  const c = Math.cos(a);
  const s = Math.sin(a);
  if (axis === 'X') return Float64Array.of(1, 0, 0, 0, c, -s, 0, s, c);
  if (axis === 'Y') return Float64Array.of(c, 0, s, 0, 1, 0, -s, 0, c);
  return Float64Array.of(c, -s, 0, s, c, 0, 0, 0, 1);
}

/** a * b (out may alias a or b). */
export function multiply(a: Mat3, b: Mat3, out: Mat3 = new Float64Array(9)): Mat3 {
  const a0 = a[0],
    a1 = a[1],
    a2 = a[2],
    a3 = a[3],
    a4 = a[4],
    a5 = a[5],
    a6 = a[6],
    a7 = a[7],
    a8 = a[8];
  const b0 = b[0],
    b1 = b[1],
    b2 = b[2],
    b3 = b[3],
    b4 = b[4],
    b5 = b[5],
    b6 = b[6],
    b7 = b[7],
    b8 = b[8];
  out[0] = a0 * b0 + a1 * b3 + a2 * b6;
  out[1] = a0 * b1 + a1 * b4 + a2 * b7;
  out[2] = a0 * b2 + a1 * b5 + a2 * b8;
  out[3] = a3 * b0 + a4 * b3 + a5 * b6;
  out[4] = a3 * b1 + a4 * b4 + a5 * b7;
  out[5] = a3 * b2 + a4 * b5 + a5 * b8;
  out[6] = a6 * b0 + a7 * b3 + a8 * b6;
  out[7] = a6 * b1 + a7 * b4 + a8 * b7;
  out[8] = a6 * b2 + a7 * b5 + a8 * b8;
  return out;
}

/** m <- m * R_axis(deg), in place and without allocating (the per-frame path of the BVH mapping). */
export function rotateLocal(m: Mat3, axis: Axis, deg: number): Mat3 {
  const a = deg * DEG;
  const c = Math.cos(a);
  const s = Math.sin(a);
  // Columns (p, q) change: for X (1, 2), Y (2, 0), Z (0, 1); p' = p c + q s, q' = q c - p s.
  const p = axis === 'X' ? 1 : axis === 'Y' ? 2 : 0;
  const q = axis === 'X' ? 2 : axis === 'Y' ? 0 : 1;
  for (let r = 0; r < 9; r += 3) {
    const mp = m[r + p];
    const mq = m[r + q];
    m[r + p] = mp * c + mq * s;
    m[r + q] = mq * c - mp * s;
  }
  return m;
}

export function transpose(m: Mat3): Mat3 {
  return Float64Array.of(m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8]);
}

export function applyToVector(m: Mat3, v: readonly [number, number, number]): [number, number, number] {
  return [
    m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
    m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
    m[6] * v[0] + m[7] * v[1] + m[8] * v[2],
  ];
}

/** Matrix of Euler angles in the given order. */
export function eulerToMatrix(angles: EulerAngles, order: EulerOrder): Mat3 {
  const m = identity();
  for (const axis of order as unknown as Axis[])
    rotateLocal(m, axis, axis === 'X' ? angles.x : axis === 'Y' ? angles.y : angles.z);
  return m;
}

const clamp = (v: number) => (v < -1 ? -1 : Math.min(v, 1));
/** Beyond this |sin| of the middle angle the first and last axes are (almost) aligned: gimbal lock. */
const GIMBAL = 0.9999999;

/**
 * Euler angles (degrees) of a rotation matrix in the given order. The middle angle lies in [-90, 90],
 * the others in (-180, 180]; at gimbal lock the last angle is set to 0 (three.js's convention).
 */
export function matrixToEuler(m: Mat3, order: EulerOrder): EulerAngles {
  const m11 = m[0],
    m12 = m[1],
    m13 = m[2],
    m21 = m[3],
    m22 = m[4],
    m23 = m[5],
    m31 = m[6],
    m32 = m[7],
    m33 = m[8];
  let x = 0;
  let y = 0;
  let z = 0;
  switch (order) {
    case 'XYZ':
      y = Math.asin(clamp(m13));
      if (Math.abs(m13) < GIMBAL) {
        x = Math.atan2(-m23, m33);
        z = Math.atan2(-m12, m11);
      } else x = Math.atan2(m32, m22);
      break;
    case 'YXZ':
      x = Math.asin(-clamp(m23));
      if (Math.abs(m23) < GIMBAL) {
        y = Math.atan2(m13, m33);
        z = Math.atan2(m21, m22);
      } else y = Math.atan2(-m31, m11);
      break;
    case 'ZXY':
      x = Math.asin(clamp(m32));
      if (Math.abs(m32) < GIMBAL) {
        y = Math.atan2(-m31, m33);
        z = Math.atan2(-m12, m22);
      } else z = Math.atan2(m21, m11);
      break;
    case 'ZYX':
      y = Math.asin(-clamp(m31));
      if (Math.abs(m31) < GIMBAL) {
        x = Math.atan2(m32, m33);
        z = Math.atan2(m21, m11);
      } else z = Math.atan2(-m12, m22);
      break;
    case 'YZX':
      z = Math.asin(clamp(m21));
      if (Math.abs(m21) < GIMBAL) {
        x = Math.atan2(-m23, m22);
        y = Math.atan2(-m31, m11);
      } else y = Math.atan2(m13, m33);
      break;
    case 'XZY':
      z = Math.asin(-clamp(m12));
      if (Math.abs(m12) < GIMBAL) {
        x = Math.atan2(m32, m22);
        y = Math.atan2(m13, m11);
      } else x = Math.atan2(-m23, m33);
      break;
  }
  return { x: x / DEG, y: y / DEG, z: z / DEG };
}

/** Unit quaternion [w, x, y, z]. */
export type Quat = [number, number, number, number];

export function quatFromAxisAngle(axis: Axis, deg: number): Quat {
  const h = (deg * DEG) / 2;
  const s = Math.sin(h);
  return [Math.cos(h), axis === 'X' ? s : 0, axis === 'Y' ? s : 0, axis === 'Z' ? s : 0];
}

/** Hamilton product a * b (apply b, then a). */
export function quatMultiply(a: Quat, b: Quat): Quat {
  const [aw, ax, ay, az] = a;
  const [bw, bx, by, bz] = b;
  return [
    aw * bw - ax * bx - ay * by - az * bz,
    aw * bx + ax * bw + ay * bz - az * by,
    aw * by - ax * bz + ay * bw + az * bx,
    aw * bz + ax * by - ay * bx + az * bw,
  ];
}

export function quatToMatrix(q: Quat): Mat3 {
  const [w, x, y, z] = q;
  return Float64Array.of(
    1 - 2 * (y * y + z * z),
    2 * (x * y - w * z),
    2 * (x * z + w * y),
    2 * (x * y + w * z),
    1 - 2 * (x * x + z * z),
    2 * (y * z - w * x),
    2 * (x * z - w * y),
    2 * (y * z + w * x),
    1 - 2 * (x * x + y * y),
  );
}

/** Quaternion of a rotation matrix (Shepperd's method: branch on the largest diagonal term). */
export function matrixToQuat(m: Mat3): Quat {
  const [m11, m12, m13, m21, m22, m23, m31, m32, m33] = m;
  const tr = m11 + m22 + m33;
  let q: Quat;
  if (tr > 0) {
    const s = 0.5 / Math.sqrt(tr + 1);
    q = [0.25 / s, (m32 - m23) * s, (m13 - m31) * s, (m21 - m12) * s];
  } else if (m11 > m22 && m11 > m33) {
    const s = 2 * Math.sqrt(1 + m11 - m22 - m33);
    q = [(m32 - m23) / s, 0.25 * s, (m12 + m21) / s, (m13 + m31) / s];
  } else if (m22 > m33) {
    const s = 2 * Math.sqrt(1 + m22 - m11 - m33);
    q = [(m13 - m31) / s, (m12 + m21) / s, 0.25 * s, (m23 + m32) / s];
  } else {
    const s = 2 * Math.sqrt(1 + m33 - m11 - m22);
    q = [(m21 - m12) / s, (m13 + m31) / s, (m23 + m32) / s, 0.25 * s];
  }
  return q[0] < 0 ? [-q[0], -q[1], -q[2], -q[3]] : q;
}

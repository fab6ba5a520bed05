import * as THREE from 'three';

/** A named bone at `pos` in its parent's frame with rest rotation `rot` (Euler XYZ, radians), for test rigs. */
export function restBone(
  name: string,
  pos: [number, number, number],
  rot: [number, number, number],
): THREE.Bone {
  const b = new THREE.Bone();
  b.name = name;
  b.position.set(...pos);
  b.quaternion.setFromEuler(new THREE.Euler(...rot));
  return b;
}

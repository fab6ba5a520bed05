import * as THREE from 'three';

/**
 * A body part under construction: an indexed geometry in bind-pose world space with one colour,
 * per-vertex bone weights and optional morph-target positions, merged later into one SkinnedMesh.
 */
export interface Part {
  geometry: THREE.BufferGeometry;
  color: THREE.Color;
  /** Up to 4 (boneIndex, weight) pairs for a vertex at this bind-pose position. */
  weights: (p: THREE.Vector3) => [number, number][];
  /** Morph name -> absolute morphed positions (same vertex order), or a function of the base position. */
  morphs?: Record<string, Float32Array | ((p: THREE.Vector3, i: number) => THREE.Vector3 | null)>;
  glossy?: boolean;
  /** Keep the given normals under morphs (patches lying on a surface). */
  fixedNormals?: boolean;
}

export const rigid = (bone: number) => (): [number, number][] => [[bone, 1]];

/** Smooth blend from bone a (below y0) to bone b (above y1). */
export const blendY =
  (a: number, b: number, y0: number, y1: number) =>
  (p: THREE.Vector3): [number, number][] => {
    const t = Math.min(1, Math.max(0, (p.y - y0) / (y1 - y0)));
    const s = t * t * (3 - 2 * t);
    return [
      [a, 1 - s],
      [b, s],
    ];
  };

/** Merges parts into one geometry with colour, skin and morph attributes; matte parts first, then glossy (2 groups). */
export function mergeParts(parts: Part[], morphNames: readonly string[]): THREE.BufferGeometry {
  const ordered = [...parts.filter((p) => !p.glossy), ...parts.filter((p) => p.glossy)];
  let nVert = 0;
  let nIdx = 0;
  for (const p of ordered) {
    if (!p.geometry.index) p.geometry = p.geometry.index ? p.geometry : indexed(p.geometry);
    if (!p.geometry.getAttribute('normal')) p.geometry.computeVertexNormals();
    nVert += p.geometry.getAttribute('position').count;
    nIdx += p.geometry.index!.count;
  }
  const pos = new Float32Array(nVert * 3);
  const nor = new Float32Array(nVert * 3);
  const col = new Float32Array(nVert * 3);
  const skI = new Uint16Array(nVert * 4);
  const skW = new Float32Array(nVert * 4);
  const idx = new Uint32Array(nIdx);
  const morphPos = morphNames.map(() => new Float32Array(nVert * 3));
  const morphNor = morphNames.map(() => new Float32Array(nVert * 3));
  const v = new THREE.Vector3();
  let vo = 0;
  let io = 0;
  let glossyStart = -1;
  for (const part of ordered) {
    if (part.glossy && glossyStart < 0) glossyStart = io;
    const g = part.geometry;
    const gp = g.getAttribute('position');
    const gn = g.getAttribute('normal');
    const gi = g.index!;
    // Plain arrays, read directly: this runs once per page load, mostly before the JIT has warmed up,
    // where every accessor call counts.
    const pa = packed(gp);
    const na = packed(gn);
    const { r, g: gc, b } = part.color;
    for (let i = 0; i < gp.count; i++) {
      const o = (vo + i) * 3;
      const x = pa[i * 3];
      const y = pa[i * 3 + 1];
      const z = pa[i * 3 + 2];
      v.set(x, y, z);
      pos[o] = x;
      pos[o + 1] = y;
      pos[o + 2] = z;
      nor[o] = na[i * 3];
      nor[o + 1] = na[i * 3 + 1];
      nor[o + 2] = na[i * 3 + 2];
      col[o] = r;
      col[o + 1] = gc;
      col[o + 2] = b;
      const w = part.weights(v);
      let sum = 0;
      for (let k = 0; k < Math.min(4, w.length); k++) sum += w[k][1];
      for (let k = 0; k < Math.min(4, w.length); k++) {
        // A slot without weight names joint 0, so no joint is listed where it has no influence (glTF).
        skI[(vo + i) * 4 + k] = w[k][1] > 0 ? w[k][0] : 0;
        skW[(vo + i) * 4 + k] = w[k][1] / sum;
      }
    }
    // Morph targets: deltas from the base, normals re-derived from the morphed surface.
    morphNames.forEach((name, m) => {
      const spec = part.morphs?.[name];
      if (!spec) return;
      const morphed = new Float32Array(gp.count * 3);
      for (let i = 0; i < gp.count; i++) {
        v.set(pa[i * 3], pa[i * 3 + 1], pa[i * 3 + 2]);
        let q: THREE.Vector3 | null = null;
        if (typeof spec === 'function') q = spec(v.clone(), i);
        else q = new THREE.Vector3(spec[i * 3], spec[i * 3 + 1], spec[i * 3 + 2]);
        if (!q) q = v;
        morphed[i * 3] = q.x;
        morphed[i * 3 + 1] = q.y;
        morphed[i * 3 + 2] = q.z;
      }
      const dp = morphPos[m];
      const moved: number[] = [];
      for (let i = 0; i < gp.count; i++) {
        const o = (vo + i) * 3;
        dp[o] = morphed[i * 3] - pos[o];
        dp[o + 1] = morphed[i * 3 + 1] - pos[o + 1];
        dp[o + 2] = morphed[i * 3 + 2] - pos[o + 2];
        if (Math.abs(dp[o]) + Math.abs(dp[o + 1]) + Math.abs(dp[o + 2]) > 1e-7) moved.push(i);
      }
      // Recomputed normals differ from analytic ones at seams; only take the change where the shape moved
      // (none to compute for a part that keeps its normals, or that this shape does not move).
      if (part.fixedNormals || moved.length === 0) return;
      const mg = new THREE.BufferGeometry();
      mg.setAttribute('position', new THREE.BufferAttribute(morphed, 3));
      mg.setIndex(gi.clone());
      mg.computeVertexNormals();
      const mn = mg.getAttribute('normal').array;
      const dn = morphNor[m];
      for (const i of moved) {
        const o = (vo + i) * 3;
        dn[o] = mn[i * 3] - nor[o];
        dn[o + 1] = mn[i * 3 + 1] - nor[o + 1];
        dn[o + 2] = mn[i * 3 + 2] - nor[o + 2];
      }
    });
    const ia = gi.array;
    for (let i = 0; i < gi.count; i++) idx[io + i] = ia[i] + vo;
    vo += gp.count;
    io += gi.count;
  }
  const out = new THREE.BufferGeometry();
  out.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  out.setAttribute('normal', new THREE.BufferAttribute(nor, 3));
  out.setAttribute('color', new THREE.BufferAttribute(col, 3));
  out.setAttribute('skinIndex', new THREE.BufferAttribute(skI, 4));
  out.setAttribute('skinWeight', new THREE.BufferAttribute(skW, 4));
  out.setIndex(new THREE.BufferAttribute(idx, 1));
  if (morphNames.length > 0) {
    out.morphAttributes.position = morphPos.map((a, m) => {
      const attr = new THREE.BufferAttribute(a, 3);
      attr.name = morphNames[m];
      return attr;
    });
    out.morphAttributes.normal = morphNor.map((a) => new THREE.BufferAttribute(a, 3));
    out.morphTargetsRelative = true;
  }
  const split = glossyStart < 0 ? nIdx : glossyStart;
  out.addGroup(0, split, 0);
  if (split < nIdx) out.addGroup(split, nIdx - split, 1);
  out.computeBoundingSphere();
  return out;
}

/** An attribute's values as one array of itemSize-strided numbers (a copy when interleaved or normalized). */
function packed(a: THREE.BufferAttribute | THREE.InterleavedBufferAttribute): ArrayLike<number> {
  if (
    !(a as THREE.InterleavedBufferAttribute).isInterleavedBufferAttribute &&
    !a.normalized &&
    a.itemSize === 3
  )
    return (a as THREE.BufferAttribute).array;
  const out = new Float32Array(a.count * 3);
  for (let i = 0; i < a.count; i++) {
    out[i * 3] = a.getX(i);
    out[i * 3 + 1] = a.getY(i);
    out[i * 3 + 2] = a.getZ(i);
  }
  return out;
}

function indexed(g: THREE.BufferGeometry): THREE.BufferGeometry {
  const n = g.getAttribute('position').count;
  const idx = new Uint32Array(n);
  for (let i = 0; i < n; i++) idx[i] = i;
  g.setIndex(new THREE.BufferAttribute(idx, 1));
  return g;
}

/** Applies a transform to a fresh geometry (returns it for chaining). */
export function placed(
  g: THREE.BufferGeometry,
  position: [number, number, number],
  rotation: [number, number, number] = [0, 0, 0],
  scale: [number, number, number] = [1, 1, 1],
): THREE.BufferGeometry {
  const m = new THREE.Matrix4().compose(
    new THREE.Vector3(...position),
    new THREE.Quaternion().setFromEuler(new THREE.Euler(...rotation)),
    new THREE.Vector3(...scale),
  );
  g.applyMatrix4(m);
  return g;
}

/** A capsule between two points. */
export function capsuleBetween(
  a: THREE.Vector3,
  b: THREE.Vector3,
  radius: number,
  radial = 16,
): THREE.BufferGeometry {
  const len = a.distanceTo(b);
  const g = new THREE.CapsuleGeometry(radius, len, 4, radial);
  const q = new THREE.Quaternion().setFromUnitVectors(
    new THREE.Vector3(0, 1, 0),
    b.clone().sub(a).normalize(),
  );
  g.applyQuaternion(q);
  const mid = a.clone().add(b).multiplyScalar(0.5);
  g.translate(mid.x, mid.y, mid.z);
  return g;
}

/**
 * The character's head: the static parts (skull, hair, ears, nose, eyes) and the moving face features
 * (lids, brows, mouth, cheeks) with the ARKit-named morph targets (FACE_SHAPES) and the blink's
 * in-between correctives.
 */
import * as THREE from 'three';
import { FACE_SHAPES, type FaceShape } from '../face/face-shapes.ts';
import type { Palette } from './character-palettes.ts';
import { BONE_INDEX as B } from './character-skeleton.ts';
import { mergeParts, type Part, placed, rigid } from './geometry-parts.ts';
import { INBETWEEN_SUFFIX } from './rig.ts';

/** The blink sweeps the lids over the eyeball: they carry in-between correctives (rig.ts). */
const INBETWEEN_SHAPES = ['eyeBlinkLeft', 'eyeBlinkRight'].map((s) => s + INBETWEEN_SUFFIX);

const positionsOf = (g: THREE.BufferGeometry) => g.getAttribute('position').array as Float32Array;

/** base + (mid - (base + full) / 2): what the straight path misses at w = 1/2 (rig.ts INBETWEEN_SUFFIX). */
function inbetweenTarget(
  base: THREE.BufferGeometry,
  full: THREE.BufferGeometry,
  mid: THREE.BufferGeometry,
): Float32Array {
  const b = positionsOf(base);
  const f = positionsOf(full);
  const m = positionsOf(mid);
  return b.map((x, i) => x + m[i] - (x + f[i]) / 2);
}

/** Head sphere: centre and radius (world, bind pose). */
const HEAD_C = new THREE.Vector3(0, 1.665, 0.01);
const HEAD_R = 0.165;

/** A point on the front of the head at face coordinates (x right-to-left, y up), lifted off the skin. */
function onHead(x: number, y: number, lift = 0): THREE.Vector3 {
  const r = HEAD_R + lift;
  const z = Math.sqrt(Math.max(0, r * r - x * x - y * y));
  return new THREE.Vector3(HEAD_C.x + x, HEAD_C.y + y, HEAD_C.z + z);
}

type Weights = Partial<Record<FaceShape, number>>;

/**
 * A disc-like patch laid on the head: a centre and `rings` concentric rings out to the outline, so its
 * triangles stay small and hug the curved surface; returns the geometry and a re-layout for other weights
 * (positions are linear in the weights before projection, as morph targets need).
 */
function faceFan(
  outline: (theta: number, w: Weights) => [number, number],
  centre: (w: Weights) => [number, number],
  lift: number,
  segments = 40,
  rings = 4,
): { geometry: THREE.BufferGeometry; at: (w: Weights) => Float32Array } {
  const at = (w: Weights): Float32Array => {
    const out = new Float32Array((1 + rings * segments) * 3);
    const c = centre(w);
    onHead(c[0], c[1], lift).toArray(out, 0);
    for (let s = 0; s < segments; s++) {
      const [x, y] = outline((2 * Math.PI * s) / segments, w);
      for (let r = 1; r <= rings; r++) {
        const f = r / rings;
        onHead(c[0] + (x - c[0]) * f, c[1] + (y - c[1]) * f, lift).toArray(
          out,
          (1 + (r - 1) * segments + s) * 3,
        );
      }
    }
    return out;
  };
  const idx: number[] = [];
  const v = (r: number, s: number) => (r === 0 ? 0 : 1 + (r - 1) * segments + (s % segments));
  for (let s = 0; s < segments; s++) {
    idx.push(0, v(1, s), v(1, s + 1));
    for (let r = 1; r < rings; r++) {
      idx.push(v(r, s), v(r + 1, s), v(r + 1, s + 1));
      idx.push(v(r, s), v(r + 1, s + 1), v(r, s + 1));
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(at({}), 3));
  g.setIndex(idx);
  setHeadNormals(g);
  return { geometry: g, at };
}

/** Normals of a patch lying on the head: the head's outward normal (also valid for degenerate patches). */
function setHeadNormals(g: THREE.BufferGeometry): void {
  const p = g.getAttribute('position');
  const n = new Float32Array(p.count * 3);
  const v = new THREE.Vector3();
  for (let i = 0; i < p.count; i++)
    v.fromBufferAttribute(p, i)
      .sub(HEAD_C)
      .normalize()
      .toArray(n, i * 3);
  g.setAttribute('normal', new THREE.BufferAttribute(n, 3));
}

/** Laughing mouth outline: a thin smile line at rest; the jaw drops the lower edge into a "D". */
function mouthPoint(theta: number, w: Weights): [number, number] {
  const c = Math.cos(theta);
  const s = Math.sin(theta);
  const sl = w.mouthSmileLeft ?? 0;
  const sr = w.mouthSmileRight ?? 0;
  const j = w.jawOpen ?? 0;
  const f = w.mouthFunnel ?? 0;
  const smile = (sl + sr) / 2;
  const side = (sl * (1 + c)) / 2 + (sr * (1 - c)) / 2;
  const half = 0.04 + 0.014 * smile - 0.018 * f;
  let y = s >= 0 ? s * (0.0022 + 0.009 * j + 0.01 * f) : s * (0.0032 + 0.05 * j + 0.012 * f);
  y += side * 0.017 * c * c - 0.004 * smile * (1 - c * c);
  return [half * c, MOUTH_Y + y];
}
const MOUTH_Y = -0.072;

/** The head in two geometries: static parts, and the morphing features (morph cost only where it moves). */
export function buildHeadGeometry(
  pal: Palette,
  col: (h: number) => THREE.Color,
): { head: THREE.BufferGeometry; features: THREE.BufferGeometry } {
  const head = rigid(B.head);
  const parts: Part[] = [];
  const H = HEAD_C;
  const skin = col(pal.skin);
  const lid = col(pal.skin).multiplyScalar(0.93);

  parts.push({
    geometry: placed(new THREE.SphereGeometry(HEAD_R, 40, 26), [H.x, H.y, H.z], [0, 0, 0], [1, 1, 1]),
    color: skin,
    weights: head,
  });
  // Ears and nose.
  for (const sx of [1, -1]) {
    parts.push({
      geometry: placed(
        new THREE.SphereGeometry(1, 12, 8),
        [H.x + sx * HEAD_R * 0.97, H.y - 0.01, H.z - 0.01],
        [0, 0, 0],
        [0.022, 0.04, 0.03],
      ),
      color: lid,
      weights: head,
    });
  }
  const nose = onHead(0, -0.028, -0.006);
  parts.push({
    geometry: placed(
      new THREE.SphereGeometry(0.021, 14, 10),
      [nose.x, nose.y, nose.z],
      [0, 0, 0],
      [1.05, 0.85, 0.9],
    ),
    color: col(pal.skin).multiplyScalar(0.95).lerp(col(0xe88f7a), 0.15),
    weights: head,
  });

  // Hair: a cap tipped back, the back of the head, a fringe of tufts and a curl on top.
  const hair = col(pal.hair);
  parts.push({
    geometry: placed(
      new THREE.SphereGeometry(HEAD_R * 1.07, 32, 10, 0, Math.PI * 2, 0, Math.PI * 0.36),
      [H.x, H.y + 0.004, H.z - 0.004],
      [-0.32, 0, 0],
    ),
    color: hair,
    weights: head,
  });
  parts.push({
    geometry: placed(new THREE.SphereGeometry(HEAD_R * 1.05, 20, 14, Math.PI, Math.PI, 0, Math.PI * 0.7), [
      H.x,
      H.y,
      H.z - 0.004,
    ]),
    color: hair,
    weights: head,
  });
  for (let i = -3; i <= 3; i++) {
    const a = (i / 3) * 1.05;
    const x = Math.sin(a) * HEAD_R * 0.93;
    const z = Math.cos(a) * HEAD_R * 0.93;
    const y = 0.118 - Math.abs(i) * 0.005;
    parts.push({
      geometry: placed(
        new THREE.SphereGeometry(1, 12, 8),
        [H.x + x, H.y + y, H.z + z - 0.01],
        [0.5, a, -i * 0.12],
        [0.046, 0.026, 0.03],
      ),
      color: hair,
      weights: head,
    });
  }
  parts.push({
    geometry: placed(
      new THREE.TorusGeometry(0.03, 0.011, 8, 20, Math.PI * 1.4),
      [H.x + 0.01, H.y + HEAD_R * 1.06 + 0.018, H.z - 0.02],
      [0, 0.4, 0.3],
    ),
    color: hair,
    weights: head,
  });

  // Eyes: glossy sclera, iris, pupil, highlight; skin lids whose sweep the morphs change.
  for (const side of ['Left', 'Right'] as const) {
    const sx = side === 'Left' ? 1 : -1;
    const ex = 0.06 * sx;
    const ey = 0.012;
    const n = onHead(ex, ey).sub(H).normalize();
    const c = H.clone().addScaledVector(n, HEAD_R - 0.014);
    const rE = 0.031;
    parts.push({
      geometry: placed(new THREE.SphereGeometry(rE, 20, 14), [c.x, c.y, c.z]),
      color: col(0xfbfaf6),
      weights: head,
      glossy: true,
    });
    parts.push({
      geometry: placed(
        new THREE.SphereGeometry(0.019, 16, 10),
        [c.x, c.y - 0.001, c.z + rE - 0.006],
        [0, 0, 0],
        [1, 1.08, 0.45],
      ),
      color: col(pal.iris),
      weights: head,
      glossy: true,
    });
    parts.push({
      geometry: placed(
        new THREE.SphereGeometry(0.0095, 12, 8),
        [c.x, c.y - 0.001, c.z + rE - 0.0025],
        [0, 0, 0],
        [1, 1.08, 0.4],
      ),
      color: col(0x15121a),
      weights: head,
      glossy: true,
    });
    parts.push({
      geometry: placed(new THREE.SphereGeometry(0.0042, 8, 6), [c.x + 0.006, c.y + 0.007, c.z + rE - 0.0005]),
      color: col(0xffffff),
      weights: head,
      glossy: true,
    });
    const rL = 0.037;
    const lidGeo = (thetaStart: number, thetaLength: number) =>
      placed(new THREE.SphereGeometry(rL, 24, 10, 0, Math.PI, thetaStart, thetaLength), [c.x, c.y, c.z]);
    const blink = `eyeBlink${side}`;
    const upper = lidGeo(0, Math.PI * 0.24);
    const upperClosed = lidGeo(0, Math.PI * 0.7);
    parts.push({
      geometry: upper,
      color: lid,
      weights: head,
      morphs: {
        [blink]: positionsOf(upperClosed),
        [blink + INBETWEEN_SUFFIX]: inbetweenTarget(upper, upperClosed, lidGeo(0, Math.PI * 0.47)),
      },
    });
    const lower = lidGeo(Math.PI * 0.75, Math.PI * 0.25);
    const lowerSquint = lidGeo(Math.PI * 0.58, Math.PI * 0.42);
    parts.push({
      geometry: lower,
      color: lid,
      weights: head,
      morphs: { [`eyeSquint${side}`]: lowerSquint.getAttribute('position').array as Float32Array },
    });
    // Lash line on the upper lid edge: follows the blink.
    const lash = (theta: number) =>
      placed(
        new THREE.TorusGeometry(rL * Math.sin(theta), 0.0026, 6, 20, Math.PI),
        [c.x, c.y + rL * Math.cos(theta), c.z],
        [Math.PI / 2, Math.PI, 0],
      );
    const lashOpen = lash(Math.PI * 0.24);
    const lashClosed = lash(Math.PI * 0.7);
    parts.push({
      geometry: lashOpen,
      color: col(pal.hair).multiplyScalar(0.6),
      weights: head,
      morphs: {
        [blink]: positionsOf(lashClosed),
        [blink + INBETWEEN_SUFFIX]: inbetweenTarget(lashOpen, lashClosed, lash(Math.PI * 0.47)),
      },
    });
    // Brow: a tube along the brow ridge; browInnerUp lifts its inner end.
    const browCurve = (lift: number) =>
      new THREE.CatmullRomCurve3(
        [0, 0.25, 0.5, 0.75, 1].map((u) => {
          const x = sx * (0.028 + 0.062 * u);
          const y = 0.056 + 0.01 * Math.sin(Math.PI * (0.2 + 0.7 * u)) - 0.006 * u + lift * (1 - u) ** 1.5;
          return onHead(x, y, 0.004);
        }),
      );
    const brow = (lift: number) => new THREE.TubeGeometry(browCurve(lift), 16, 0.0065, 6, false);
    parts.push({
      geometry: brow(0),
      color: col(pal.hair).multiplyScalar(0.85),
      weights: head,
      morphs: { browInnerUp: brow(0.02).getAttribute('position').array as Float32Array },
    });
    // Blush on the cheeks: rises and grows with cheekSquint.
    const cx = 0.098 * sx;
    const cheek = faceFan(
      (t, w) => {
        const k = w[`cheekSquint${side}`] ?? 0;
        return [
          cx + Math.cos(t) * 0.024 * (1 + 0.2 * k),
          -0.028 + 0.012 * k + Math.sin(t) * 0.015 * (1 + 0.2 * k),
        ];
      },
      (w) => [cx, -0.028 + 0.012 * (w[`cheekSquint${side}`] ?? 0)],
      0.0018,
      24,
    );
    parts.push({
      geometry: cheek.geometry,
      color: col(0xf28a86),
      weights: head,
      morphs: { [`cheekSquint${side}`]: cheek.at({ [`cheekSquint${side}`]: 1 }) },
      fixedNormals: true,
    });
  }

  // Mouth: dark interior, upper teeth and tongue that appear as the jaw opens.
  const mouthMorphs = (at: (w: Weights) => Float32Array): Record<string, Float32Array> =>
    Object.fromEntries(
      (['jawOpen', 'mouthSmileLeft', 'mouthSmileRight', 'mouthFunnel'] as const).map((s) => [
        s,
        at({ [s]: 1 }),
      ]),
    );
  const mouth = faceFan(
    mouthPoint,
    (w) => {
      const top = mouthPoint(Math.PI / 2, w)[1];
      const bottom = mouthPoint(-Math.PI / 2, w)[1];
      return [0, (top + bottom) / 2];
    },
    0.0022,
    48,
  );
  parts.push({
    geometry: mouth.geometry,
    color: col(0x6a1d2a),
    weights: head,
    morphs: mouthMorphs(mouth.at),
    fixedNormals: true,
  });

  const teethSeg = 20;
  const teethAt = (w: Weights): Float32Array => {
    const out = new Float32Array((teethSeg + 1) * 2 * 3);
    for (let i = 0; i <= teethSeg; i++) {
      const theta = Math.PI * (0.17 + (0.66 * i) / teethSeg);
      const [x, y] = mouthPoint(theta, w);
      const drop = 0.0035 + 0.011 * (w.jawOpen ?? 0);
      onHead(x * 0.94, y - 0.0008, 0.0032).toArray(out, i * 6);
      onHead(x * 0.94, y - drop * (0.6 + 0.4 * Math.sin(theta)), 0.0032).toArray(out, i * 6 + 3);
    }
    // At rest the strip collapses onto the lip line.
    if ((w.jawOpen ?? 0) === 0)
      for (let i = 0; i <= teethSeg; i++) for (let k = 0; k < 3; k++) out[i * 6 + 3 + k] = out[i * 6 + k];
    return out;
  };
  const teethIdx: number[] = [];
  for (let i = 0; i < teethSeg; i++) {
    const a = i * 2;
    teethIdx.push(a, a + 2, a + 1, a + 1, a + 2, a + 3);
  }
  const teeth = new THREE.BufferGeometry();
  teeth.setAttribute('position', new THREE.BufferAttribute(teethAt({}), 3));
  teeth.setIndex(teethIdx);
  setHeadNormals(teeth);
  const teethMorphs = mouthMorphs(teethAt);
  // The strip's smile shapes must not open it by themselves: keep its height a jaw effect only.
  parts.push({
    geometry: teeth,
    color: col(0xfdfcf7),
    weights: head,
    morphs: teethMorphs,
    glossy: true,
    fixedNormals: true,
  });

  const tongue = faceFan(
    (t, w) => {
      const j = w.jawOpen ?? 0;
      const [, low] = mouthPoint(-Math.PI / 2, w);
      return [Math.cos(t) * 0.022 * j, low + 0.004 + 0.013 * j + Math.sin(t) * 0.011 * j];
    },
    (w) => [0, mouthPoint(-Math.PI / 2, w)[1] + 0.004 + 0.013 * (w.jawOpen ?? 0)],
    0.0028,
    24,
  );
  parts.push({
    geometry: tongue.geometry,
    color: col(0xd9626e),
    weights: head,
    morphs: mouthMorphs(tongue.at),
    fixedNormals: true,
  });
  return {
    head: mergeParts(
      parts.filter((p) => !p.morphs),
      [],
    ),
    features: mergeParts(
      parts.filter((p) => p.morphs),
      [...FACE_SHAPES, ...INBETWEEN_SHAPES],
    ),
  };
}

/** The character's body (torso, shirt, arms, hands, legs) as one skinned geometry of rigid and blended parts. */
import * as THREE from 'three';
import type { Palette } from './character-palettes.ts';
import { BONE_INDEX as B, BONE_POS, type BoneName } from './character-skeleton.ts';
import { blendY, capsuleBetween, mergeParts, type Part, placed, rigid } from './geometry-parts.ts';

export function buildBodyGeometry(pal: Palette, col: (h: number) => THREE.Color): THREE.BufferGeometry {
  const parts: Part[] = [];
  const lathe = (profile: [number, number][], zScale: number): THREE.BufferGeometry => {
    const g = new THREE.LatheGeometry(
      profile.map(([r, y]) => new THREE.Vector2(r, y)),
      40,
    );
    g.scale(1, 1, zScale);
    return g;
  };
  // Shirt: a soft barrel from the waist to the shoulders.
  parts.push({
    geometry: lathe(
      [
        [0.0, 0.9],
        [0.158, 0.9],
        [0.17, 0.98],
        [0.165, 1.08],
        [0.178, 1.2],
        [0.182, 1.29],
        [0.165, 1.365],
        [0.12, 1.41],
        [0.06, 1.445],
        [0.0, 1.45],
      ],
      0.74,
    ),
    color: col(pal.shirt),
    weights: blendY(B.hips, B.spine, 0.96, 1.06),
  });
  // Collar and hem trims.
  parts.push({
    geometry: placed(
      new THREE.TorusGeometry(0.062, 0.014, 8, 28),
      [0, 1.445, 0],
      [Math.PI / 2, 0, 0],
      [1, 0.8, 1],
    ),
    color: col(pal.shirtTrim),
    weights: rigid(B.chest),
  });
  parts.push({
    geometry: placed(
      new THREE.TorusGeometry(0.163, 0.014, 8, 36),
      [0, 0.93, 0],
      [Math.PI / 2, 0, 0],
      [1, 0.74, 1],
    ),
    color: col(pal.shirtTrim),
    weights: blendY(B.hips, B.spine, 0.96, 1.06),
  });
  // Emblem on the chest.
  parts.push({
    geometry: placed(
      new THREE.SphereGeometry(0.032, 20, 10),
      [-0.075, 1.27, 0.128],
      [0, -0.25, 0],
      [1, 1, 0.25],
    ),
    color: col(pal.emblem),
    weights: rigid(B.chest),
  });
  // Trousers: hips and legs; shoes.
  parts.push({
    geometry: lathe(
      [
        [0.0, 0.8],
        [0.15, 0.8],
        [0.162, 0.88],
        [0.157, 0.95],
        [0.0, 0.97],
      ],
      0.74,
    ),
    color: col(pal.trousers),
    weights: rigid(B.hips),
  });
  for (const sx of [1, -1]) {
    parts.push({
      geometry: capsuleBetween(
        new THREE.Vector3(0.085 * sx, 0.1, 0),
        new THREE.Vector3(0.08 * sx, 0.84, 0),
        0.068,
      ),
      color: col(pal.trousers),
      weights: rigid(B.hips),
    });
    parts.push({
      geometry: placed(
        new THREE.SphereGeometry(1, 16, 10),
        [0.088 * sx, 0.05, 0.045],
        [0, 0, 0],
        [0.075, 0.055, 0.13],
      ),
      color: col(pal.shoes),
      weights: rigid(B.hips),
    });
  }
  // Neck: bends between chest and head.
  parts.push({
    geometry: placed(new THREE.CylinderGeometry(0.048, 0.056, 0.16, 20, 6), [0, 1.5, 0.005]),
    color: col(pal.skin),
    weights: blendY(B.chest, B.head, 1.46, 1.54),
  });
  // Arms: sleeve caps on the shoulders, short sleeves, skin forearms, round hands resting on the belly.
  for (const side of ['left', 'right'] as const) {
    const sx = side === 'left' ? 1 : -1;
    const pos = (n: BoneName) => new THREE.Vector3(...BONE_POS[n]);
    const shoulder = B[`${side}Shoulder`];
    const upper = B[`${side}UpperArm`];
    const lower = B[`${side}LowerArm`];
    const hand = B[`${side}Hand`];
    const sh = pos(`${side}UpperArm`);
    const el = pos(`${side}LowerArm`);
    const wr = pos(`${side}Hand`);
    parts.push({
      geometry: placed(new THREE.SphereGeometry(0.072, 16, 10), [sh.x - 0.01 * sx, sh.y - 0.005, sh.z]),
      color: col(pal.shirt),
      weights: rigid(shoulder),
    });
    const mid = sh.clone().lerp(el, 0.55);
    parts.push({
      geometry: capsuleBetween(sh, mid, 0.062),
      color: col(pal.shirt),
      weights: rigid(upper),
    });
    parts.push({
      geometry: capsuleBetween(mid, el, 0.046),
      color: col(pal.skin),
      weights: rigid(upper),
    });
    parts.push({
      geometry: capsuleBetween(el, wr, 0.042),
      color: col(pal.skin),
      weights: rigid(lower),
    });
    parts.push({
      geometry: placed(
        new THREE.SphereGeometry(0.052, 14, 10),
        [wr.x, wr.y, wr.z + 0.01],
        [0, 0, 0],
        [1, 0.85, 0.7],
      ),
      color: col(pal.skin),
      weights: rigid(hand),
    });
  }
  return mergeParts(parts, []);
}

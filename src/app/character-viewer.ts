import * as THREE from 'three';
import { N_STREAMS, STREAMS } from '../core/streams.ts';
import { FACE_SHAPES } from '../face/face-shapes.ts';
import { buildCharacter } from '../render/character.ts';
import { INBETWEEN_SUFFIX, inbetweenWeight } from '../render/rig.ts';
import { Stage } from '../render/stage.ts';

/** character.html: the character with a slider for each angle and each face shape. */
const canvas = document.getElementById('canvas') as HTMLCanvasElement;
const stage = new Stage(canvas, {
  preserveDrawingBuffer: true,
  antialias: new URLSearchParams(location.search).get('aa') !== '0',
});
const ch = buildCharacter();
stage.setCharacters([ch.root]);
const angles = new Float64Array(N_STREAMS);

function slider(
  parent: HTMLElement,
  name: string,
  min: number,
  max: number,
  step: number,
  onInput: (v: number) => void,
): void {
  const label = document.createElement('label');
  label.textContent = name;
  const input = document.createElement('input');
  input.type = 'range';
  input.min = String(min);
  input.max = String(max);
  input.step = String(step);
  input.value = '0';
  input.id = `s-${name}`;
  input.addEventListener('input', () => onInput(Number(input.value)));
  label.append(input);
  parent.append(label);
}

STREAMS.forEach((s, i) => {
  slider(document.getElementById('angles')!, s, -30, 30, 0.5, (v) => {
    angles[i] = v;
    pose();
  });
});
for (const shape of FACE_SHAPES) {
  slider(document.getElementById('shapes')!, shape, 0, 1, 0.01, (v) => {
    setShape(shape, v);
  });
}

/** Sets a face shape, and its in-between corrective when the mesh has one (rig.ts). */
function setShape(shape: string, v: number): void {
  const dict = ch.face.morphTargetDictionary!;
  const inf = ch.face.morphTargetInfluences!;
  if (dict[shape] !== undefined) inf[dict[shape]] = v;
  const mid = dict[shape + INBETWEEN_SUFFIX];
  if (mid !== undefined) inf[mid] = inbetweenWeight(v);
}

function pose(): void {
  const d = THREE.MathUtils.DEG2RAD;
  ch.bones.head.quaternion.setFromEuler(new THREE.Euler(angles[0] * d, angles[1] * d, angles[2] * d, 'YXZ'));
  ch.bones.spine.quaternion.setFromEuler(new THREE.Euler(angles[3] * d, angles[4] * d, angles[5] * d, 'YXZ'));
}

function resize(): void {
  const r = canvas.parentElement!.getBoundingClientRect();
  stage.resize(r.width, r.height);
}
new ResizeObserver(resize).observe(canvas.parentElement!);
resize();
stage.renderer.setAnimationLoop(() => stage.render());
// For scripted screenshots: set shapes and angles from the console / tests.
Object.assign(globalThis, {
  laughStage: stage,
  laughCharacter: {
    set(shape: string, v: number) {
      setShape(shape, v);
    },
    angles(a: number[]) {
      a.forEach((v, i) => {
        angles[i] = v;
      });
      pose();
    },
  },
});

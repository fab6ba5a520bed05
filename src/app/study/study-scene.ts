import * as THREE from 'three';
import type { Motion } from '../../core/types.ts';
import type { FaceTrack } from '../../face/face-shapes.ts';
import { buildCharacter, type Character, PALETTES } from '../../render/character.ts';
import { buildLaughClip } from '../../render/clip.ts';
import { type Rig, rigFromObject } from '../../render/rig.ts';
import { Stage } from '../../render/stage.ts';

/**
 * The study's stage: one or two figures of the SAME character (one palette: the study judges motion,
 * not appearance, so the two sides must look identical), one clip and mixer per figure. Adapted from
 * src/app/scene-view.ts, which gives its two figures different palettes.
 */
export interface StudyTake {
  motion: Motion;
  face: FaceTrack;
}

export class StudyScene {
  readonly stage: Stage;
  readonly characters: Character[];
  private rigs: Rig[];
  mixers: THREE.AnimationMixer[] = [];

  constructor(canvas: HTMLCanvasElement) {
    this.stage = new Stage(canvas, { preserveDrawingBuffer: true });
    this.characters = [buildCharacter(PALETTES.teal), buildCharacter(PALETTES.teal)];
    this.rigs = this.characters.map((c) => rigFromObject(c.root));
  }

  setTakes(takes: StudyTake[]): void {
    for (const m of this.mixers) m.stopAllAction();
    this.mixers = [];
    const roots: THREE.Object3D[] = [];
    const pivots: (number | undefined)[] = [];
    takes.slice(0, 2).forEach((take, i) => {
      const rig = this.rigs[i];
      // Back to the rest pose before a new clip binds (bindings capture the original state).
      for (const rb of Object.values(rig.bones)) rb?.bone.quaternion.copy(rb.rest);
      const root = this.characters[i].root;
      const mixer = new THREE.AnimationMixer(root);
      mixer.clipAction(buildLaughClip(take.motion, take.face, rig, { name: `take${i}`, fps: 60 })).play();
      this.mixers.push(mixer);
      roots.push(root);
      root.updateMatrixWorld(true);
      pivots.push(rig.bones.torso?.bone.getWorldPosition(new THREE.Vector3()).y);
    });
    this.stage.setCharacters(roots, pivots);
  }

  render(): void {
    this.stage.render();
  }
}

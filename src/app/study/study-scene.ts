import * as THREE from 'three';
import type { Motion } from '../../core/types.ts';
import type { FaceTrack } from '../../face/face-shapes.ts';
import { buildCharacter, type Character, PALETTES } from '../../render/character.ts';
import { buildLaughClip } from '../../render/clip.ts';
import { type Rig, rigFromObject } from '../../render/rig.ts';
import { Stage } from '../../render/stage.ts';

/**
 * The study's stage: one figure per stimulus shown, all of the SAME character (one palette: the study
 * judges motion, not appearance, so the sides must look identical), one clip and mixer per figure.
 * Adapted from src/app/scene-view.ts, which gives its two figures different palettes.
 */
export interface StudyTake {
  motion: Motion;
  face: FaceTrack;
}

export class StudyScene {
  readonly stage: Stage;
  readonly characters: Character[] = [];
  private rigs: Rig[] = [];
  private shown = 0;
  mixers: THREE.AnimationMixer[] = [];

  constructor(canvas: HTMLCanvasElement) {
    this.stage = new Stage(canvas, { preserveDrawingBuffer: true });
  }

  setTakes(takes: StudyTake[]): void {
    for (const m of this.mixers) m.stopAllAction();
    this.mixers = [];
    while (this.characters.length < takes.length) {
      const c = buildCharacter(PALETTES.teal);
      this.characters.push(c);
      this.rigs.push(rigFromObject(c.root));
    }
    this.shown = takes.length;
    const roots: THREE.Object3D[] = [];
    const pivots: (number | undefined)[] = [];
    takes.forEach((take, i) => {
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

  /**
   * Each figure's horizontal centre on the canvas, in CSS pixels from its left edge: the centre of the
   * figure's bounding box as it stands, through the camera (the stage turns the figures a little,
   * so the middle of a canvas half is not the middle of its figure).
   */
  figureCentresPx(cssWidth: number): number[] {
    const box = new THREE.Box3();
    const c = new THREE.Vector3();
    this.stage.camera.updateMatrixWorld();
    return this.characters.slice(0, this.shown).map((ch) => {
      ch.root.updateMatrixWorld(true);
      box.setFromObject(ch.root, true).getCenter(c);
      c.project(this.stage.camera);
      return ((c.x + 1) / 2) * cssWidth;
    });
  }

  render(): void {
    this.stage.render();
  }
}

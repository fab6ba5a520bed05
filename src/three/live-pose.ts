/**
 * Puts one live frame (6 angles, face weights) straight on a rig, without an AnimationClip: live
 * frames arrive a few at a time, faster than clips could be rebuilt. The same mapping as a clip's
 * (src/render/clip.ts boneQuaternion: the delta about the parent's rest axes; face weights times the
 * binding's gain, in-between correctives weighted).
 */
import * as THREE from 'three';
import { FACE_SHAPES } from '../face/face-shapes.ts';
import { boneQuaternion } from '../render/clip.ts';
import { inbetweenWeight, type Rig } from '../render/rig.ts';

const DEG = Math.PI / 180;

type Setter = { setValue(source: number[], offset: number): void };

export class LivePose {
  readonly rig: Rig;
  private readonly face: { binding: Setter; shape: number; gain: number; inbetween: boolean }[];
  private readonly q = new THREE.Quaternion();
  private readonly value = [0];

  constructor(rig: Rig) {
    this.rig = rig;
    this.face = rig.face
      .map((fb) => ({
        // A clip's track name, bound the way the mixer binds it (setValue is added at run time).
        binding: new THREE.PropertyBinding(rig.root, fb.track) as unknown as Setter,
        shape: FACE_SHAPES.indexOf(fb.shape),
        gain: fb.gain,
        inbetween: !!fb.inbetween,
      }))
      .filter((f) => f.shape >= 0);
  }

  /** angles: head pitch, yaw, roll, torso pitch, yaw, roll (degrees); face: FACE_SHAPES order. */
  apply(angles: ArrayLike<number>, face: ArrayLike<number> | null): void {
    const { torso, head } = this.rig.bones;
    if (torso)
      torso.bone.quaternion.copy(
        boneQuaternion(torso, angles[3] * DEG, angles[4] * DEG, angles[5] * DEG, this.q),
      );
    if (head)
      head.bone.quaternion.copy(
        boneQuaternion(head, angles[0] * DEG, angles[1] * DEG, angles[2] * DEG, this.q),
      );
    if (!face) return;
    for (const f of this.face) {
      const w = Math.min(1, Math.max(0, face[f.shape] * f.gain));
      this.value[0] = f.inbetween ? inbetweenWeight(w) : w;
      f.binding.setValue(this.value, 0);
    }
  }

  /** Back to the rest pose (bones) and a neutral face. */
  reset(): void {
    for (const rb of Object.values(this.rig.bones)) rb?.bone.quaternion.copy(rb.rest);
    this.value[0] = 0;
    for (const f of this.face) f.binding.setValue(this.value, 0);
  }
}

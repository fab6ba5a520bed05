import { FACE_SHAPES, type FaceShape } from '../face/face-shapes.ts';
import type { FacingCue } from '../render/avatar-pose.ts';
import { ROLES, type RigOptions, type Role } from '../render/rig.ts';
import type { Avatar } from './scene-view.ts';

/** The avatar controls' text: the mapping field, the facing menu, what an avatar drives. */

/**
 * 'torso=Spine1, head=Head, jawOpen=Surprised' -> bone roles and face shapes. Unknown keys are
 * returned so the page can say they were not used.
 */
export function parseAvatarMap(text: string): RigOptions & { unknown: string[] } {
  const mapping: Partial<Record<Role, string>> = {};
  const faceMapping: Partial<Record<FaceShape, string>> = {};
  const unknown: string[] = [];
  for (const kv of text.split(',')) {
    const [k, v] = kv.split('=').map((s) => s.trim());
    if (!k || !v) {
      if (kv.trim()) unknown.push(kv.trim());
      continue;
    }
    if ((ROLES as readonly string[]).includes(k)) mapping[k as Role] = v;
    else if ((FACE_SHAPES as readonly string[]).includes(k)) faceMapping[k as FaceShape] = v;
    else unknown.push(k);
  }
  return { mapping, faceMapping, unknown };
}

const CUE_TEXT: Record<FacingCue, string> = {
  sides: 'its left and right bones',
  toes: 'its toes',
  face: 'its face',
  none: 'nothing (assumed +Z)',
};

const deg = (rad: number) => Math.round((rad * 180) / Math.PI + 360) % 360;

/** The facing menu's first entry: what the detection found. */
export function detectedFacingLabel(a: Avatar): string {
  return `Towards the camera (turned ${deg(a.standing.detectedYaw)}°, read from ${CUE_TEXT[a.standing.cue]})`;
}

/** The menu value -> a turn for SceneView.setAvatarYaw. */
export function facingChoice(value: string): number | 'auto' {
  const d = Number(value);
  return value === 'auto' || !Number.isFinite(d) ? 'auto' : (d * Math.PI) / 180;
}

/** What the laugh drives on the avatar, in a sentence per part. */
export function describeAvatar(a: Avatar): { pose: string; bones: string; face: string } {
  const s = a.standing;
  const pose = [
    s.yaw === s.detectedYaw
      ? `turned ${deg(s.yaw)}° to face the camera (read from ${CUE_TEXT[s.cue]})`
      : `turned ${deg(s.yaw)}° by hand`,
    ...(Math.abs(s.headTurn) > 0 ? [`head turned ${Math.round(Math.abs(s.headTurn))}° to face forward`] : []),
    ...(s.relaxed.length
      ? [`${s.relaxed.length === 2 ? 'arms' : `${s.relaxed[0]} arm`} lowered to rest`]
      : []),
  ].join(', ');
  const bones = `driving ${Object.keys(a.rig.bones).join(', ')}`;
  const { driven, unused } = a.face;
  const face = driven.length
    ? `face: ${driven.join(', ')}${unused.length ? ` (not used: ${unused.join(', ')})` : ''}`
    : unused.length
      ? `face: none of its expressions (${unused.join(', ')}) match a laugh shape; map one, e.g. jawOpen=${unused[0]}`
      : 'face: it has no expressions';
  return { pose, bones, face };
}

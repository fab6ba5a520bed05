/**
 * The six motion streams and the angle convention shared by every format, model and renderer.
 *
 * Axes as three.js: Y up, the character faces +Z, Euler order YXZ, degrees.
 * pitch = X rotation (+ bends forward / nods down), yaw = Y (+ turns to the character's left),
 * roll = Z (+ tilts to the character's right). Head angles are relative to the torso,
 * torso angles relative to the pelvis.
 */
export const STREAMS = [
  'head_pitch',
  'head_yaw',
  'head_roll',
  'torso_pitch',
  'torso_yaw',
  'torso_roll',
] as const;
export type StreamName = (typeof STREAMS)[number];
export const N_STREAMS = STREAMS.length;

/** Motion and feature frame rate of the paper's corpus (section 2). */
export const FPS = 125;

export const ANGLE_CONVENTION = {
  units: 'degrees',
  axes: 'three.js: Y up, character faces +Z',
  eulerOrder: 'YXZ',
  pitch: 'X rotation, + bends forward / nods down',
  yaw: 'Y rotation, + turns to the character left',
  roll: 'Z rotation, + tilts to the character right',
  head: 'relative to torso',
  torso: 'relative to pelvis',
} as const;

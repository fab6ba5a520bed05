/** The character's skeleton: VRM humanoid bone names, bind-pose positions (world, metres) and parents. */
export const BONE_NAMES = [
  'hips',
  'spine',
  'chest',
  'neck',
  'head',
  'leftShoulder',
  'leftUpperArm',
  'leftLowerArm',
  'leftHand',
  'rightShoulder',
  'rightUpperArm',
  'rightLowerArm',
  'rightHand',
] as const;
export type BoneName = (typeof BONE_NAMES)[number];

/** Bind-pose world positions (metres; faces +Z, Y up). */
export const BONE_POS: Record<BoneName, [number, number, number]> = {
  hips: [0, 0.95, 0],
  spine: [0, 1.02, 0],
  chest: [0, 1.24, 0],
  neck: [0, 1.44, 0],
  head: [0, 1.51, 0],
  leftShoulder: [0.05, 1.4, 0],
  leftUpperArm: [0.2, 1.37, 0],
  leftLowerArm: [0.25, 1.12, 0.03],
  leftHand: [0.13, 1.02, 0.16],
  rightShoulder: [-0.05, 1.4, 0],
  rightUpperArm: [-0.2, 1.37, 0],
  rightLowerArm: [-0.25, 1.12, 0.03],
  rightHand: [-0.13, 1.02, 0.16],
};
export const BONE_PARENT: Partial<Record<BoneName, BoneName>> = {
  spine: 'hips',
  chest: 'spine',
  neck: 'chest',
  head: 'neck',
  leftShoulder: 'chest',
  leftUpperArm: 'leftShoulder',
  leftLowerArm: 'leftUpperArm',
  leftHand: 'leftLowerArm',
  rightShoulder: 'chest',
  rightUpperArm: 'rightShoulder',
  rightLowerArm: 'rightUpperArm',
  rightHand: 'rightLowerArm',
};
/** A bone's index in BONE_NAMES (the skin index of the geometry's vertices). */
export const BONE_INDEX = Object.fromEntries(BONE_NAMES.map((n, i) => [n, i])) as Record<BoneName, number>;

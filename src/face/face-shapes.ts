/**
 * The ARKit-named blendshapes the face track drives (Apple ARFaceAnchor.BlendShapeLocation names,
 * the de-facto web standard for face rigs). Any avatar with morph targets of these names can play it.
 */
export const FACE_SHAPES = [
  'jawOpen',
  'mouthFunnel',
  'mouthSmileLeft',
  'mouthSmileRight',
  'cheekSquintLeft',
  'cheekSquintRight',
  'eyeSquintLeft',
  'eyeSquintRight',
  'eyeBlinkLeft',
  'eyeBlinkRight',
  'browInnerUp',
] as const;
export type FaceShape = (typeof FACE_SHAPES)[number];

/** Weights in [0, 1] for each shape, sampled at `fps` from t = 0. */
export interface FaceTrack {
  fps: number;
  names: readonly FaceShape[];
  /** values[i][k] = weight of names[i] at frame k. */
  values: Float32Array[];
}

/** Weight of one shape at time t (linear interpolation, clamped to the ends). */
export function sampleFace(track: FaceTrack, shape: FaceShape, t: number): number {
  const i = track.names.indexOf(shape);
  if (i < 0) return 0;
  const v = track.values[i];
  if (v.length === 0) return 0;
  const x = Math.min(Math.max(t * track.fps, 0), v.length - 1);
  const k = Math.floor(x);
  const f = x - k;
  return k + 1 < v.length ? v[k] * (1 - f) + v[k + 1] * f : v[k];
}

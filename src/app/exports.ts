import type * as THREE from 'three';
import { STREAMS } from '../core/streams.ts';
import type { AudioFeatures, Motion, PhoneSegment } from '../core/types.ts';
import type { FaceTrack } from '../face/face-shapes.ts';
import { writeBvh } from '../formats/bvh.ts';
import { type BvhArmTracks, motionToBvh } from '../formats/bvh-motion.ts';
import { writeLaughTextGrid } from '../formats/laugh-textgrid.ts';
import type { AudioClockedPlayer } from '../render/audio-clocked-player.ts';
import { withWebmDuration } from './webm-duration.ts';

/** Downloads of a take: BVH, glTF clip, JSON curves, TextGrid, WebM video with the sound. */
export function download(data: BlobPart, filename: string, type: string): void {
  const blob = new Blob([data], { type });
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = filename;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

/** BVH of a take: torso and head, and the shoulders and arms when their tracks are given. */
export function bvhText(motion: Motion, arms?: BvhArmTracks): string {
  return writeBvh(motionToBvh(motion, { arms }));
}

/** Download names: 'laugh-ctplhmm-seed1.bvh', 'laugh-recorded.bvh' (the take, not the sound's title). */
export function takeFileName(take: { model: string; seed: number } | undefined, ext: string): string {
  if (!take) return `laugh.${ext}`;
  return take.model === 'recorded' ? `laugh-recorded.${ext}` : `laugh-${take.model}-seed${take.seed}.${ext}`;
}

export function textGridText(phones: PhoneSegment[], duration: number): string {
  return writeLaughTextGrid(phones, { xmax: duration });
}

const CURVES_FORMAT = 'laughmotion-curves';

/** The take as plain JSON: angle curves (degrees, corpus convention), face weights, phones, features. */
export function curvesJson(take: {
  label: string;
  model: string;
  seed: number;
  motion: Motion;
  face: FaceTrack | null;
  phones: PhoneSegment[];
  features: AudioFeatures | null;
}): string {
  const round = (a: ArrayLike<number>, d = 4) => Array.from(a, (v) => Number(v.toFixed(d)));
  return JSON.stringify({
    format: CURVES_FORMAT,
    version: 1,
    label: take.label,
    model: take.model,
    seed: take.seed,
    convention: 'three.js axes: Y up, faces +Z; Euler YXZ; degrees; head relative to torso, torso to pelvis',
    fps: take.motion.fps,
    angles: Object.fromEntries(STREAMS.map((s, i) => [s, round(take.motion.streams[i])])),
    face: take.face
      ? {
          fps: take.face.fps,
          weights: Object.fromEntries(take.face.names.map((n, i) => [n, round(take.face!.values[i], 3)])),
        }
      : null,
    phones: take.phones,
    features: take.features
      ? {
          fps: take.features.fps,
          pitchHz: round(take.features.pitchHz, 2),
          energyDb: round(take.features.energyDb, 2),
        }
      : null,
  });
}

/** The figure and its clip as GLB (laughmotion/three's exporter: skinned meshes as glTF root nodes). */
export async function gltfBinary(
  root: THREE.Object3D,
  clip: THREE.AnimationClip,
): Promise<Uint8Array<ArrayBuffer>> {
  const { objectToGlb } = await import('../three/export-glb.ts');
  return objectToGlb(root, [clip]);
}

/**
 * Records the canvas and the sound while the take plays once from the start. The canvas stream's
 * frames follow the page's real frame rate (../shared/toolchain.md 6), so a slow machine gives a
 * choppier video, never a desynchronised one: both tracks are captured live.
 */
export async function recordWebm(canvas: HTMLCanvasElement, player: AudioClockedPlayer): Promise<Blob> {
  const mime = ['video/webm;codecs=vp8,opus', 'video/webm;codecs=vp9,opus', 'video/webm'].find((m) =>
    MediaRecorder.isTypeSupported(m),
  );
  const video = canvas.captureStream(30);
  const dest = player.ctx.createMediaStreamDestination();
  player.output.connect(dest);
  const stream = new MediaStream([...video.getVideoTracks(), ...dest.stream.getAudioTracks()]);
  const rec = new MediaRecorder(stream, { mimeType: mime, videoBitsPerSecond: 2_500_000 });
  const chunks: Blob[] = [];
  rec.ondataavailable = (e) => {
    if (e.data.size > 0) chunks.push(e.data);
  };
  const stopped = new Promise<void>((resolve) => {
    rec.onstop = () => resolve();
  });
  const wasLoop = player.loop;
  player.pause();
  player.setLoop(false);
  player.seek(0);
  rec.start(250);
  await player.play();
  await new Promise<void>((resolve) => {
    const prev = player.onEnded;
    player.onEnded = () => {
      player.onEnded = prev;
      prev?.();
      resolve();
    };
  });
  rec.stop();
  await stopped;
  player.output.disconnect(dest);
  for (const t of video.getTracks()) t.stop();
  player.setLoop(wasLoop);
  const raw = new Uint8Array(await new Blob(chunks).arrayBuffer());
  return new Blob([withWebmDuration(raw, player.duration) as Uint8Array<ArrayBuffer>], {
    type: 'video/webm',
  });
}

import type { Motion } from '../../core/types.ts';
import { FACE_SHAPES, type FaceShape, type FaceTrack } from '../../face/face-shapes.ts';
import { readMotionCsv } from '../../formats/motion-csv.ts';
import type { ClientTrial } from './api-client.ts';

/** One trial's files: the shared audio and face track, and each condition's motion. */
export interface LoadedTrial {
  audio: AudioBuffer;
  face: FaceTrack;
  motions: Motion[];
}

async function bytes(url: string): Promise<ArrayBuffer> {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: ${r.status} ${r.statusText}`);
  return r.arrayBuffer();
}

function parseFace(text: string, url: string): FaceTrack {
  const j = JSON.parse(text) as { fps: number; names: string[]; values: number[][] };
  if (!(j.fps > 0) || !Array.isArray(j.names) || !Array.isArray(j.values))
    throw new Error(`${url}: not a face track (fps, names, values)`);
  const names = j.names.filter((n): n is FaceShape => (FACE_SHAPES as readonly string[]).includes(n));
  return { fps: j.fps, names, values: names.map((n) => Float32Array.from(j.values[j.names.indexOf(n)])) };
}

export async function loadTrial(ctx: AudioContext, t: ClientTrial): Promise<LoadedTrial> {
  const [wav, faceText, ...motionBytes] = await Promise.all([
    bytes(t.audio),
    bytes(t.face).then((b) => new TextDecoder().decode(b)),
    ...t.stimuli.map((s) => bytes(s.motion)),
  ]);
  const audio = await ctx.decodeAudioData(wav);
  const motions = motionBytes.map((b, i) => readMotionCsv(new Uint8Array(b), t.stimuli[i].motion));
  return { audio, face: parseFace(faceText, t.face), motions };
}

/**
 * Writes episodes in the corpus folder layout `<corpus>/<subject>/<episode>.wav`, `.TextGrid`, and
 * `.motion.csv` or `.bvh`. Every file is written to a temporary name in the same folder and renamed
 * into place, so an error (or a kill) never leaves a half-written file under a corpus name.
 */
import { mkdir, rename, rm, writeFile } from 'node:fs/promises';
import path from 'node:path';
import type { Episode } from '../../core/types.ts';
import { writeBvh } from '../../formats/bvh.ts';
import { motionToBvh } from '../../formats/bvh-motion.ts';
import { writeLaughTextGrid } from '../../formats/laugh-textgrid.ts';
import { writeMotionCsv } from '../../formats/motion-csv.ts';
import type { TextGridFormat } from '../../formats/textgrid.ts';
import { encodeWav, type WavBitDepth } from '../../formats/wav.ts';

export type MotionFormat = 'csv' | 'bvh';

export interface WriteEpisodeOptions {
  motionFormat?: MotionFormat;
  /** WAV sample format, default 16-bit PCM. */
  bitDepth?: WavBitDepth;
  textGridFormat?: TextGridFormat;
}

export interface WrittenEpisode {
  wavPath: string;
  textGridPath: string;
  motionPath: string;
}

let tmpCounter = 0;

/** Write `data` to `target` atomically (temp file in the same folder, then rename). */
export async function writeFileAtomic(target: string, data: Uint8Array | string): Promise<void> {
  const tmp = path.join(path.dirname(target), `.${path.basename(target)}.${process.pid}.${++tmpCounter}.tmp`);
  try {
    await writeFile(tmp, data);
    await rename(tmp, target);
  } catch (e) {
    await rm(tmp, { force: true });
    throw e;
  }
}

/** A subject or episode name must be one plain path segment. */
function checkName(kind: string, name: string): void {
  if (!name || name === '.' || name === '..' || /[/\\\0]/.test(name)) {
    throw new RangeError(`writeEpisode: ${kind} "${name}" is not a valid file name`);
  }
}

/**
 * Write one episode under `<dir>/<subject>/`. The audio's end sets the TextGrid's xmax. A motion file
 * in the other format left from an earlier write is removed, so the folder stays unambiguous.
 */
export async function writeEpisode(
  dir: string,
  episode: Episode,
  options: WriteEpisodeOptions = {},
): Promise<WrittenEpisode> {
  checkName('subject', episode.subject);
  checkName('episode id', episode.id);
  const motionFormat = options.motionFormat ?? 'csv';
  const folder = path.join(dir, episode.subject);
  await mkdir(folder, { recursive: true });
  const base = path.join(folder, episode.id);
  const wavPath = `${base}.wav`;
  const textGridPath = `${base}.TextGrid`;
  const motionPath = motionFormat === 'bvh' ? `${base}.bvh` : `${base}.motion.csv`;
  const otherMotion = motionFormat === 'bvh' ? `${base}.motion.csv` : `${base}.bvh`;
  // Encode everything first: a bad episode throws before any file is touched.
  const wav = encodeWav(episode.audio, { bitDepth: options.bitDepth ?? 16 });
  const audioSeconds = episode.audio.channels[0].length / episode.audio.sampleRate;
  const tg = writeLaughTextGrid(episode.phones, {
    format: options.textGridFormat ?? 'long',
    xmax: audioSeconds,
  });
  const motion =
    motionFormat === 'bvh' ? writeBvh(motionToBvh(episode.motion)) : writeMotionCsv(episode.motion);
  await writeFileAtomic(wavPath, wav);
  await writeFileAtomic(textGridPath, tg);
  await writeFileAtomic(motionPath, motion);
  await rm(otherMotion, { force: true });
  return { wavPath, textGridPath, motionPath };
}

/** Write `<dir>/corpus.json` atomically (pretty-printed). */
export async function writeCorpusMeta(dir: string, meta: unknown): Promise<string> {
  await mkdir(dir, { recursive: true });
  const p = path.join(dir, 'corpus.json');
  await writeFileAtomic(p, `${JSON.stringify(meta, null, 2)}\n`);
  return p;
}

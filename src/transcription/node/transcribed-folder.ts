/**
 * Node-only: a folder of transcribed recordings for phone training, `<dir>/<speaker>/<id>.<audio>`
 * with `<id>.TextGrid` beside it (tiers "phones" and "intensity", as the page's phone editor or
 * transcribeToTextGrid export them, or corrected in Praat). Motion files, when present (a full
 * corpus), are not read: phone training needs none.
 */
import { readdir, readFile } from 'node:fs/promises';
import path from 'node:path';
import { readAudioFile } from '../../analysis/node/read-audio-file.ts';
import { FormatError } from '../../core/errors.ts';
import type { AudioData, PhoneSegment } from '../../core/types.ts';
import { readLaughTextGrid } from '../../formats/laugh-textgrid.ts';

export interface TranscribedRef {
  subject: string;
  id: string;
  audioPath: string;
  textGridPath: string;
}

export interface TranscribedRecording {
  subject: string;
  id: string;
  audio: AudioData;
  phones: PhoneSegment[];
}

const AUDIO = ['.wav', '.ogg', '.oga', '.mp3', '.flac', '.m4a', '.opus', '.webm'];
const byName = (a: string, b: string) => a.localeCompare(b, 'en', { numeric: true });

/** The recordings of the given speakers (default all), each audio file paired with its TextGrid. */
export async function listTranscribed(dir: string, subjects?: readonly string[]): Promise<TranscribedRef[]> {
  let entries: import('node:fs').Dirent[];
  try {
    entries = await readdir(dir, { withFileTypes: true });
  } catch {
    throw new FormatError(dir, 'folder', 'a folder of speaker folders', 'no such folder');
  }
  const speakers = entries
    .filter((e) => e.isDirectory() && !e.name.startsWith('.'))
    .map((e) => e.name)
    .filter((s) => !subjects || subjects.includes(s))
    .sort(byName);
  const missing = (subjects ?? []).filter((s) => !speakers.includes(s));
  if (missing.length) throw new FormatError(dir, 'subjects', `speaker folders ${missing.join(', ')}`);
  const refs: TranscribedRef[] = [];
  const lacking: string[] = [];
  for (const subject of speakers) {
    const files = (await readdir(path.join(dir, subject))).filter((f) => !f.startsWith('.'));
    const grids = new Map(
      files.filter((f) => f.toLowerCase().endsWith('.textgrid')).map((f) => [f.slice(0, -9), f]),
    );
    const audios = files.filter((f) => AUDIO.some((x) => f.toLowerCase().endsWith(x))).sort(byName);
    for (const f of audios) {
      const id = f.slice(0, f.lastIndexOf('.'));
      const tg = grids.get(id);
      if (!tg) {
        lacking.push(`${subject}/${f}`);
        continue;
      }
      refs.push({
        subject,
        id,
        audioPath: path.join(dir, subject, f),
        textGridPath: path.join(dir, subject, tg),
      });
    }
  }
  if (lacking.length)
    throw new FormatError(
      dir,
      'recordings',
      'a .TextGrid beside each audio file',
      `none for ${lacking.join(', ')}`,
    );
  return refs;
}

export async function readTranscribed(ref: TranscribedRef): Promise<TranscribedRecording> {
  const audio = readAudioFile(ref.audioPath);
  const tg = await readFile(ref.textGridPath);
  const { phones } = readLaughTextGrid(
    new Uint8Array(tg.buffer, tg.byteOffset, tg.byteLength),
    ref.textGridPath,
  );
  return { subject: ref.subject, id: ref.id, audio, phones };
}

/**
 * Reads a corpus folder: `<corpus>/<subject>/<episode>.wav`, `<episode>.TextGrid`, and motion as
 * `<episode>.motion.csv` or `<episode>.bvh`; optional `<corpus>/corpus.json` (generator metadata).
 * Only this thin layer touches the file system; the parsers in src/formats take bytes.
 */
import { readdir, readFile, stat } from 'node:fs/promises';
import path from 'node:path';
import { FormatError } from '../../core/errors.ts';
import type { Episode } from '../../core/types.ts';
import { parseBvh } from '../../formats/bvh.ts';
import { type BvhFacing, type BvhMapping, bvhToMotion } from '../../formats/bvh-motion.ts';
import { readLaughTextGrid } from '../../formats/laugh-textgrid.ts';
import { MAX_TEXT_BYTES, MAX_WAV_BYTES } from '../../formats/limits.ts';
import { readMotionCsv } from '../../formats/motion-csv.ts';
import { decodeWav } from '../../formats/wav.ts';

export interface EpisodeRef {
  subject: string;
  id: string;
  wavPath: string;
  textGridPath: string;
  motionPath: string;
}

export interface ReadEpisodeOptions {
  /** Joint mapping(s) for BVH motion (default: the common rigs in DEFAULT_BVH_MAPPINGS). */
  bvhMapping?: BvhMapping | readonly BvhMapping[];
  bvhFacing?: BvhFacing;
  /** Receives non-fatal remarks (aliased phone labels, length mismatches). */
  onWarning?: (message: string) => void;
}

export interface ReadCorpusOptions extends ReadEpisodeOptions {
  /** Only these subjects (folder names). */
  subjects?: readonly string[];
}

export interface Corpus {
  episodes: Episode[];
  /** Parsed corpus.json, or null when there is none. */
  meta: unknown | null;
  warnings: string[];
}

const SUFFIXES = [
  { suffix: '.motion.csv', key: 'csv' },
  { suffix: '.wav', key: 'wav' },
  { suffix: '.textgrid', key: 'textgrid' },
  { suffix: '.bvh', key: 'bvh' },
] as const;
type FileKey = (typeof SUFFIXES)[number]['key'];

/** Natural order: digit runs compare as numbers ("ep2" < "ep10"), the rest by code unit. */
function naturalCompare(a: string, b: string): number {
  const re = /(\d+)|(\D+)/g;
  const pa = a.match(re) ?? [];
  const pb = b.match(re) ?? [];
  for (let i = 0; i < Math.min(pa.length, pb.length); i++) {
    const x = pa[i];
    const y = pb[i];
    if (x === y) continue;
    const dx = /^\d/.test(x);
    const dy = /^\d/.test(y);
    if (dx && dy) {
      const d = Number(x) - Number(y);
      if (d !== 0) return d;
      return x.length - y.length;
    }
    return x < y ? -1 : 1;
  }
  return pa.length - pb.length || (a < b ? -1 : a > b ? 1 : 0);
}

async function checkFileSize(file: string, limit: number): Promise<void> {
  const { size } = await stat(file);
  if (size > limit)
    throw new FormatError(file, 'byte 0', `a file of at most ${limit} bytes (input limit)`, `${size} bytes`);
}

async function isDirectory(p: string): Promise<boolean> {
  try {
    return (await stat(p)).isDirectory();
  } catch {
    return false;
  }
}

/**
 * The episodes of a corpus folder, sorted by subject then episode (natural order). Every episode must
 * have its three files; otherwise one FormatError lists each episode and what it lacks.
 */
export async function listEpisodes(
  dir: string,
  options: { subjects?: readonly string[] } = {},
): Promise<EpisodeRef[]> {
  if (!(await isDirectory(dir))) throw new FormatError(dir, 'folder', 'a corpus folder', 'no such folder');
  const entries = await readdir(dir, { withFileTypes: true });
  let subjects = entries
    .filter((e) => e.isDirectory() && !e.name.startsWith('.'))
    .map((e) => e.name)
    .sort(naturalCompare);
  if (options.subjects) {
    const missing = options.subjects.filter((s) => !subjects.includes(s));
    if (missing.length) {
      throw new FormatError(
        dir,
        'subjects',
        `subject folders ${missing.join(', ')}`,
        `only ${subjects.join(', ') || 'none'}`,
      );
    }
    subjects = subjects.filter((s) => options.subjects!.includes(s));
  }
  const refs: EpisodeRef[] = [];
  const problems: string[] = [];
  for (const subject of subjects) {
    const folder = path.join(dir, subject);
    const files = (await readdir(folder, { withFileTypes: true })).filter(
      (e) => e.isFile() && !e.name.startsWith('.'),
    );
    const byId = new Map<string, Partial<Record<FileKey, string>>>();
    for (const f of files) {
      const lower = f.name.toLowerCase();
      const match = SUFFIXES.find((s) => lower.endsWith(s.suffix));
      if (!match) continue;
      const id = f.name.slice(0, f.name.length - match.suffix.length);
      if (!id) continue;
      const slot = byId.get(id) ?? {};
      slot[match.key] = path.join(folder, f.name);
      byId.set(id, slot);
    }
    for (const id of [...byId.keys()].sort(naturalCompare)) {
      const s = byId.get(id)!;
      const lacks: string[] = [];
      if (!s.wav) lacks.push('.wav');
      if (!s.textgrid) lacks.push('.TextGrid');
      if (!s.csv && !s.bvh) lacks.push('.motion.csv or .bvh');
      if (s.csv && s.bvh) lacks.push('a single motion file (has both .motion.csv and .bvh)');
      if (lacks.length) {
        problems.push(`${subject}/${id} lacks ${lacks.join(', ')}`);
        continue;
      }
      refs.push({
        subject,
        id,
        wavPath: s.wav!,
        textGridPath: s.textgrid!,
        motionPath: (s.csv ?? s.bvh)!,
      });
    }
  }
  if (problems.length) {
    throw new FormatError(
      dir,
      'episodes',
      'a .wav, a .TextGrid and one motion file per episode',
      problems.join('; '),
    );
  }
  return refs;
}

/** Read and parse one episode's three files. */
export async function readEpisode(ref: EpisodeRef, options: ReadEpisodeOptions = {}): Promise<Episode> {
  // Sizes are checked before reading: a huge file must not be loaded only to be refused.
  await Promise.all([
    checkFileSize(ref.wavPath, MAX_WAV_BYTES),
    checkFileSize(ref.textGridPath, MAX_TEXT_BYTES),
    checkFileSize(ref.motionPath, MAX_TEXT_BYTES),
  ]);
  const [wavBytes, tgBytes, motionBytes] = await Promise.all([
    readFile(ref.wavPath),
    readFile(ref.textGridPath),
    readFile(ref.motionPath),
  ]);
  const u8 = (b: Buffer) => new Uint8Array(b.buffer, b.byteOffset, b.byteLength);
  const audio = decodeWav(u8(wavBytes), ref.wavPath, { onWarning: options.onWarning });
  const { phones, warnings } = readLaughTextGrid(u8(tgBytes), ref.textGridPath);
  const motion = ref.motionPath.toLowerCase().endsWith('.bvh')
    ? bvhToMotion(parseBvh(u8(motionBytes), ref.motionPath), {
        mapping: options.bvhMapping,
        facing: options.bvhFacing,
        file: ref.motionPath,
      })
    : readMotionCsv(u8(motionBytes), ref.motionPath);
  const warn = options.onWarning;
  if (warn) {
    for (const w of warnings) warn(w);
    const audioS = (audio.channels[0]?.length ?? 0) / audio.sampleRate;
    const motionS = (motion.streams[0].length - 1) / motion.fps;
    if (Math.abs(audioS - motionS) > 0.1) {
      warn(`${ref.subject}/${ref.id}: audio lasts ${audioS.toFixed(3)} s but motion ${motionS.toFixed(3)} s`);
    }
  }
  return { subject: ref.subject, id: ref.id, audio, phones, motion };
}

/** Read a whole corpus (optionally some subjects), with corpus.json when present. */
export async function readCorpus(dir: string, options: ReadCorpusOptions = {}): Promise<Corpus> {
  const refs = await listEpisodes(dir, { subjects: options.subjects });
  const warnings: string[] = [];
  const onWarning = (m: string) => {
    warnings.push(m);
    options.onWarning?.(m);
  };
  let meta: unknown | null = null;
  const metaPath = path.join(dir, 'corpus.json');
  let metaText: string | null = null;
  try {
    metaText = await readFile(metaPath, 'utf8');
  } catch {
    metaText = null;
  }
  if (metaText !== null) {
    try {
      meta = JSON.parse(metaText);
    } catch (e) {
      throw new FormatError(metaPath, 'JSON', 'valid JSON', String((e as Error).message));
    }
  }
  const episodes: Episode[] = [];
  for (const ref of refs) episodes.push(await readEpisode(ref, { ...options, onWarning }));
  return { episodes, meta, warnings };
}

/**
 * The episodes of some subjects in readCorpus's order, taking a subject's episodes from `read` (episodes
 * of whole subjects already read from this folder) where they are there, reading only the others
 * (`onReading` is told which, before).
 */
export async function readSubjects(
  dir: string,
  subjects: readonly string[],
  read: readonly Episode[],
  options: ReadEpisodeOptions & { onReading?: (subjects: readonly string[]) => void } = {},
): Promise<Episode[]> {
  const have = new Set(read.map((e) => e.subject));
  const missing = subjects.filter((s) => !have.has(s));
  if (missing.length) options.onReading?.(missing);
  const fresh = missing.length ? (await readCorpus(dir, { ...options, subjects: missing })).episodes : [];
  const wanted = new Set(subjects);
  const bySubject = new Map<string, Episode[]>();
  for (const e of [...read, ...fresh]) {
    if (!wanted.has(e.subject)) continue;
    const list = bySubject.get(e.subject) ?? [];
    list.push(e);
    bySubject.set(e.subject, list);
  }
  return [...bySubject.keys()].sort(naturalCompare).flatMap((s) => bySubject.get(s)!);
}

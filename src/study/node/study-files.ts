/** Where a study's files live, the lock a running server holds on them, and opening its store. */
import { createHash } from 'node:crypto';
import { existsSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import type { StudyManifest } from '../manifest.ts';
import { StudyStore } from './storage.ts';

export function studyPaths(studyDir: string) {
  return {
    manifest: path.join(studyDir, 'manifest.json'),
    db: path.join(studyDir, 'responses.sqlite'),
    journal: path.join(studyDir, 'responses.journal.jsonl'),
    lock: path.join(studyDir, 'server.lock'),
    stimuli: path.join(studyDir, 'stimuli'),
  };
}

function alive(pid: number): boolean {
  try {
    process.kill(pid, 0);
    return true;
  } catch (e) {
    return (e as NodeJS.ErrnoException).code === 'EPERM';
  }
}

/**
 * The live server holding the study, if any ({pid, url, simulatorToken}); a stale lock (dead pid) is
 * ignored. The simulator credential lets `npm run study -- simulate` post simulated participants to it.
 */
export function serverLock(studyDir: string): { pid: number; url: string; simulatorToken?: string } | null {
  const p = studyPaths(studyDir).lock;
  if (!existsSync(p)) return null;
  try {
    const l = JSON.parse(readFileSync(p, 'utf8')) as { pid: number; url: string; simulatorToken?: string };
    return l.pid !== process.pid && alive(l.pid) ? l : null;
  } catch {
    return null;
  }
}

/** Claims the study for this process; the lock file (owner-only) also holds the simulator credential. */
export function takeLock(studyDir: string, url: string, simulatorToken?: string): () => void {
  const held = serverLock(studyDir);
  if (held) throw new Error(`${studyDir} is already served by process ${held.pid} at ${held.url}`);
  const p = studyPaths(studyDir).lock;
  writeFileSync(p, JSON.stringify({ pid: process.pid, url, simulatorToken }), { mode: 0o600 });
  return () => rmSync(p, { force: true });
}

/** What the stored answers depend on: study name, design, conditions and every sample's stimulus ids. */
export function manifestDigest(m: StudyManifest): string {
  const key = {
    name: m.name,
    design: m.design,
    conditions: m.conditions.map((c) => c.id),
    samples: m.samples.map((s) => ({ id: s.id, stimuli: s.stimuli.map((x) => [x.id, x.condition]) })),
  };
  return createHash('sha256').update(JSON.stringify(key)).digest('hex');
}

/**
 * Opens the study's database (and journal), refusing one that belongs to another study or manifest.
 * $STUDY_SNAPSHOT_MS sets how long a journalled change waits for the database file's snapshot.
 */
export function openStudyStore(
  studyDir: string,
  m: StudyManifest,
  options: { readOnly?: boolean; snapshotMs?: number } = {},
): Promise<StudyStore> {
  const files = studyPaths(studyDir);
  const fromEnv = Number(process.env.STUDY_SNAPSHOT_MS);
  return StudyStore.open(files.db, {
    journal: files.journal,
    study: m.name,
    manifestDigest: manifestDigest(m),
    readOnly: options.readOnly,
    snapshotMs: options.snapshotMs ?? (fromEnv > 0 ? fromEnv : undefined),
  });
}

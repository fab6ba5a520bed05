/**
 * Study storage under faults: the database file or the journal cannot be written, the journal ends in
 * (or holds) a torn line. Every acknowledged change survives; a thrown error means nothing was kept.
 */
import {
  appendFileSync,
  copyFileSync,
  mkdirSync,
  mkdtempSync,
  readFileSync,
  rmSync,
  writeFileSync,
} from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { afterEach, describe, expect, it } from 'vitest';
import type { Assignment } from '../../src/study/assignment.ts';
import { buildStudyServer } from '../../src/study/node/server.ts';
import { injectCall } from '../../src/study/node/simulate.ts';
import { StudyStore } from '../../src/study/node/storage.ts';
import { studyPaths } from '../../src/study/node/study-files.ts';
import { makeStudyDir } from './fixture.ts';

const dirs: string[] = [];
afterEach(() => {
  for (const d of dirs.splice(0)) rmSync(d, { recursive: true, force: true });
});

function paths() {
  const dir = mkdtempSync(path.join(os.tmpdir(), 'lm-faults-'));
  dirs.push(dir);
  return { db: path.join(dir, 'responses.sqlite'), journal: path.join(dir, 'responses.journal.jsonl') };
}

const row = (id: number) => ({
  id,
  tokenHash: `hash-${id}`,
  pattern: 0,
  assignment: { pattern: 0, trials: [] } as unknown as Assignment,
  createdAt: new Date(1_700_000_000_000 + id).toISOString(),
  age: null,
  gender: null,
  simulated: false,
});

async function openLogged(p: { db: string; journal: string | null }) {
  const log: string[] = [];
  const store = await StudyStore.open(p.db, { journal: p.journal, log: (m) => log.push(m) });
  return { store, log };
}

/** Makes `file` unwritable by rename: a non-empty folder in its place. */
function blockFile(file: string): void {
  rmSync(file, { force: true });
  mkdirSync(file);
  writeFileSync(path.join(file, 'x'), 'x');
}

describe('study storage under faults', () => {
  it('the database file cannot be replaced: the change is kept (journal), logged, and there after a restart', async () => {
    const p = paths();
    const { store, log } = await openLogged(p);
    store.addParticipant(row(1));
    store.persist();
    copyFileSync(p.db, `${p.db}.good`);
    blockFile(p.db);
    expect(() => store.addParticipant(row(2))).not.toThrow();
    expect(store.counts().participants).toBe(2);
    await store.flush();
    expect(log.join('\n')).toMatch(/not updated .*events up to 2 are kept in .*journal/);
    store.close();
    rmSync(p.db, { recursive: true });
    copyFileSync(`${p.db}.good`, p.db);
    const again = await openLogged(p);
    expect(again.store.replayed).toBe(1);
    expect(again.store.participants().map((r) => r.id)).toEqual([1, 2]);
    again.store.close();
  });

  it('the journal cannot be written: an error, nothing kept in memory or on disk', async () => {
    const p = paths();
    const { store, log } = await openLogged(p);
    store.addParticipant(row(1));
    const before = readFileSync(p.journal, 'utf8');
    rmSync(p.journal);
    mkdirSync(p.journal);
    expect(() => store.addParticipant(row(2))).toThrow();
    expect(store.counts().participants).toBe(1);
    expect(log.join('\n')).toContain('event 2 (participant) not saved');
    rmSync(p.journal, { recursive: true });
    writeFileSync(p.journal, before);
    store.addParticipant(row(3));
    store.close();
    const again = await openLogged(p);
    expect(again.store.participants().map((r) => r.id)).toEqual([1, 3]);
    again.store.close();
  });

  it('a journal ending in a partial line: the next event starts on its own line, and every event replays', async () => {
    const p = paths();
    const { store } = await openLogged(p);
    store.addParticipant(row(1));
    appendFileSync(p.journal, '{"seq":2,"at":"2026-01-01T00:00:00.000Z","type":"partici');
    store.addParticipant(row(2));
    store.addParticipant(row(3));
    store.close();
    rmSync(p.db); // replay everything from the journal
    const again = await openLogged(p);
    expect(again.store.participants().map((r) => r.id)).toEqual([1, 2, 3]);
    expect(again.log.join('\n')).toContain('line 2: a torn partial event skipped');
    again.store.close();
  });

  it('a torn line glued to the next event (older writers) still opens, with that event', async () => {
    const p = paths();
    const { store } = await openLogged(p);
    for (const id of [1, 2, 3]) store.addParticipant(row(id));
    store.close();
    const lines = readFileSync(p.journal, 'utf8').trimEnd().split('\n');
    writeFileSync(p.journal, `${lines[0]}\n${lines[1].slice(0, 30)}${lines[1]}\n${lines[2]}\n`);
    rmSync(p.db);
    const again = await openLogged(p);
    expect(again.store.participants().map((r) => r.id)).toEqual([1, 2, 3]);
    expect(again.log.join('\n')).toContain('a torn partial event before event 2 dropped');
    again.store.close();
  });

  it('without a journal, a database write that fails undoes the change and throws', async () => {
    const p = { ...paths(), journal: null };
    const { store } = await openLogged(p);
    store.addParticipant(row(1));
    blockFile(p.db);
    expect(() => store.addParticipant(row(2))).toThrow();
    expect(store.counts().participants).toBe(1);
    rmSync(p.db, { recursive: true });
    store.persist();
    store.close();
    const again = await openLogged(p);
    expect(again.store.participants().map((r) => r.id)).toEqual([1]);
    again.store.close();
  });
});

describe('study API under storage faults: a 5xx only when nothing was kept', () => {
  it('journal unwritable -> 500 and nothing stored; database file unwritable -> 201, kept after a restart', async () => {
    const { dir, manifest } = makeStudyDir('pairwise', 3);
    dirs.push(dir);
    const files = studyPaths(dir);
    const log: string[] = [];
    const store = await StudyStore.open(files.db, { journal: files.journal, log: (m) => log.push(m) });
    const app = await buildStudyServer({
      studyDir: dir,
      manifest,
      store,
      adminToken: 'admin',
      pageDir: null,
    });
    const call = injectCall(app);
    const first = await call('POST', '/api/sessions', { consent: true });
    expect(first.status).toBe(201);
    const journal = readFileSync(files.journal, 'utf8');
    rmSync(files.journal);
    mkdirSync(files.journal);
    const refused = await call('POST', '/api/sessions', { consent: true });
    expect(refused.status).toBe(500);
    expect((refused.json as { message: string }).message).toContain('nothing was saved');
    expect(store.counts().participants).toBe(1);
    rmSync(files.journal, { recursive: true });
    writeFileSync(files.journal, journal);
    copyFileSync(files.db, `${files.db}.good`);
    blockFile(files.db);
    const kept = await call('POST', '/api/sessions', { consent: true });
    expect(kept.status).toBe(201);
    await store.flush();
    expect(log.some((m) => m.includes('not updated'))).toBe(true);
    await app.close();
    store.close();
    rmSync(files.db, { recursive: true });
    copyFileSync(`${files.db}.good`, files.db);
    const again = await StudyStore.open(files.db, { journal: files.journal, log: () => {} });
    expect(again.participants().map((p) => p.id)).toEqual([1, 2]);
    again.close();
  });
});

describe('group commit: replies wait for the fsync, a failed fsync undoes and answers 500', () => {
  it('concurrent sign-ups share fsyncs; the one whose fsync fails is a 500 and is not stored', async () => {
    const { dir, manifest } = makeStudyDir('pairwise', 3);
    dirs.push(dir);
    const files = studyPaths(dir);
    const log: string[] = [];
    let syncs = 0;
    let failNext = false;
    const store = await StudyStore.open(files.db, {
      journal: files.journal,
      log: (m) => log.push(m),
      fsync: async () => {
        syncs++;
        await new Promise((r) => setTimeout(r, 5));
        if (failNext) {
          failNext = false;
          throw new Error('EIO: i/o error, fsync');
        }
      },
    });
    const app = await buildStudyServer({
      studyDir: dir,
      manifest,
      store,
      adminToken: 'admin',
      pageDir: null,
    });
    const call = injectCall(app);
    const ok = await Promise.all(
      Array.from({ length: 8 }, () => call('POST', '/api/sessions', { consent: true })),
    );
    expect(ok.map((r) => r.status)).toEqual(new Array(8).fill(201));
    expect(syncs).toBeLessThan(8);
    failNext = true;
    const failed = await call('POST', '/api/sessions', { consent: true });
    expect(failed.status).toBe(500);
    expect((failed.json as { message: string }).message).toContain('nothing was saved');
    expect(log.join('\n')).toMatch(/fsync failed .*events 9\.\.9 undone/);
    expect(store.counts().participants).toBe(8);
    const after = await call('POST', '/api/sessions', { consent: true });
    expect([after.status, (after.json as { participant: number }).participant]).toEqual([201, 9]);
    await app.close();
    store.close();
    const again = await StudyStore.open(files.db, { journal: files.journal, log: () => {} });
    expect(again.participants().map((p) => p.id)).toEqual([1, 2, 3, 4, 5, 6, 7, 8, 9]);
    again.close();
  });
});

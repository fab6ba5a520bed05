/**
 * The store answers the server's per-request reads from memory (src/study/node/participant-index.ts):
 * what it gives must be what the database holds, while changes come in, after a failed fsync undid
 * some, and after a restart (the index then rebuilt from the file and the journal).
 */
import { mkdtempSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { afterEach, describe, expect, it } from 'vitest';
import type { Assignment } from '../../src/study/assignment.ts';
import { StudyStore } from '../../src/study/node/storage.ts';

const dirs: string[] = [];
afterEach(() => {
  for (const d of dirs.splice(0)) rmSync(d, { recursive: true, force: true });
});

const T0 = Date.parse('2026-12-01T10:00:00.000Z');
const iso = (ms: number) => new Date(T0 + ms).toISOString();

const row = (id: number, pattern: number) => ({
  id,
  tokenHash: `hash-${id}`,
  pattern,
  assignment: {
    pattern,
    trials: [{ index: 0, sampleId: 's1', stimuli: ['a', 'b'] }],
  } as unknown as Assignment,
  createdAt: iso(id * 1000),
  age: 30,
  gender: null,
  simulated: false,
});

const response = (participant: number, trial: number, pick: string) => ({
  participant,
  trial,
  sampleId: 's1',
  stimuli: ['a', 'b'],
  plays: 1,
  elapsedMs: 9000,
  serverElapsedMs: 100,
  durationMs: 9000,
  answers: [
    { question: 'naturalness' as const, stimulusId: pick, condition: 'ctplhmm' as never, value: null },
    { question: 'intensity' as const, stimulusId: 'a', condition: 'ctplhmm' as never, value: 4 },
  ],
});

/** Everything the server reads per request, for participants 1..n. */
function reads(s: StudyStore, n: number) {
  return {
    next: s.nextParticipantId(),
    patterns: s.patternCounts(3, T0 + 20_000, 10_000),
    participants: Array.from({ length: n }, (_, i) => {
      const id = i + 1;
      return {
        row: s.participantByTokenHash(`hash-${id}`),
        answered: s.answeredTrials(id),
        last: s.lastActivity(id),
        r0: s.response(id, 0),
        r1: s.response(id, 1),
      };
    }),
  };
}

describe('study store: in-memory reads agree with the database', () => {
  it('while changes come in, after an fsync failure undid some, and after a restart', async () => {
    const dir = mkdtempSync(path.join(os.tmpdir(), 'lm-index-'));
    dirs.push(dir);
    const file = path.join(dir, 'responses.sqlite');
    let failNext = false;
    const store = await StudyStore.open(file, {
      log: () => {},
      fsync: async () => {
        if (failNext) {
          failNext = false;
          throw new Error('EIO: i/o error, fsync');
        }
      },
    });
    expect(store.nextParticipantId()).toBe(1);
    for (let id = 1; id <= 6; id++) store.addParticipant(row(id, id % 3));
    store.saveResponse(response(1, 0, 'a'), iso(30_000));
    store.saveResponse(response(1, 1, 'b'), iso(31_000));
    store.saveResponse(response(2, 0, 'b'), iso(32_000));
    store.finish(1, 'CODE1', iso(33_000));
    store.finish(4, 'CODE4', iso(34_000));
    await store.durable();
    const before = reads(store, 7);
    expect(before.next).toBe(7);
    // Created at 1..6 s, counted from 10 s on: only the finished ones (1 and 4, both pattern 1).
    expect(before.patterns).toEqual([0, 2, 0]);
    expect(before.participants[0].answered).toEqual([0, 1]);
    expect(before.participants[0].last).toBe(iso(31_000));
    expect(before.participants[0].r1).toEqual({
      stimuli: ['a', 'b'],
      answers: { naturalness: 'b', intensity: 4 },
    });
    expect(before.participants[0].row?.finishedAt).toBe(iso(33_000));
    expect(before.participants[6].row).toBeNull();

    // A failed fsync undoes what it would have made durable: the reads go back with it.
    store.addParticipant(row(7, 0));
    store.saveResponse(response(2, 1, 'a'), iso(35_000));
    store.finish(2, 'CODE2', iso(36_000));
    failNext = true;
    await expect(store.durable()).rejects.toThrow(/EIO/);
    expect(reads(store, 7)).toEqual(before);

    store.addParticipant({ ...row(7, 2), createdAt: iso(15_000) });
    await store.durable();
    const after = reads(store, 7);
    expect(after.participants[6].row?.pattern).toBe(2);
    // Unfinished and created within the last 10 s: it counts.
    expect(after.patterns).toEqual([0, 2, 1]);

    // A restart without a final snapshot: the file is older, the journal replayed, the index rebuilt.
    const reopened = await StudyStore.open(file, { log: () => {} });
    expect(reads(reopened, 7)).toEqual(after);
    reopened.close();
    store.close();
    const again = await StudyStore.open(file, { log: () => {} });
    expect(reads(again, 7)).toEqual(after);
    again.close();
  });
});

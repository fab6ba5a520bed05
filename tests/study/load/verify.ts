/**
 * After a load or fault run: opens the study as the server does (database file + journal replay) and
 * compares what is stored with what the server acknowledged and what it refused.
 */
import { existsSync, readFileSync } from 'node:fs';
import type { StudyManifest } from '../../../src/study/manifest.ts';
import { openStudyStore, studyPaths } from '../../../src/study/node/study-files.ts';
import type { LoadResult } from './driver.ts';

export interface RunCheck {
  /** The study opened (writable, as `study:serve` opens it); else the error. */
  opened: true | string;
  /** Acknowledged answers (one per question) missing or stored with other values. */
  lost: number;
  /** Answers stored more than once: a (participant, trial) in several journal events or rows. */
  duplicates: number;
  /** 5xx replies ("nothing was saved") whose answer is stored all the same. */
  untruthful5xx: number;
  storedAnswers: number;
  ackedAnswers: number;
  participants: number;
}

export async function checkRun(dir: string, m: StudyManifest, r: LoadResult): Promise<RunCheck> {
  const files = studyPaths(dir);
  let store: Awaited<ReturnType<typeof openStudyStore>>;
  try {
    store = await openStudyStore(dir, m);
  } catch (e) {
    return {
      opened: (e as Error).message,
      lost: Number.NaN,
      duplicates: Number.NaN,
      untruthful5xx: Number.NaN,
      storedAnswers: 0,
      ackedAnswers: 0,
      participants: 0,
    };
  }
  try {
    const rows = store.exportRows();
    const stored = new Map<string, number>();
    const value = new Map<string, string>();
    for (const x of rows) {
      const k = `${x.participant}:${x.trial}:${x.question}`;
      stored.set(k, (stored.get(k) ?? 0) + 1);
      value.set(k, x.stimulusId);
    }
    let lost = 0;
    let ackedAnswers = 0;
    for (const a of r.acked)
      for (const [q, v] of Object.entries(a.answers)) {
        ackedAnswers++;
        if (value.get(`${a.participant}:${a.trial}:${q}`) !== v) lost++;
      }
    let duplicates = [...stored.values()].filter((n) => n > 1).length;
    if (existsSync(files.journal)) {
      const seen = new Set<string>();
      for (const line of readFileSync(files.journal, 'utf8').split('\n')) {
        if (!line.startsWith('{')) continue;
        let ev: { type?: string; response?: { participant: number; trial: number } };
        try {
          ev = JSON.parse(line);
        } catch {
          continue; // a torn line (never acknowledged)
        }
        if (ev.type !== 'response' || !ev.response) continue;
        const k = `${ev.response.participant}:${ev.response.trial}`;
        if (seen.has(k)) duplicates++;
        seen.add(k);
      }
    }
    const ackedKeys = new Set(r.acked.map((a) => `${a.participant}:${a.trial}`));
    const untruthful5xx = r.refused.filter(
      (x) =>
        !ackedKeys.has(`${x.participant}:${x.trial}`) &&
        stored.has(`${x.participant}:${x.trial}:${Object.keys(x.answers)[0]}`),
    ).length;
    // A sign-up refused with a 5xx must not have left a participant behind.
    const participants = store.counts().participants;
    const extra = participants - r.sessionsAcked - r.sessionsUnknown;
    return {
      opened: true,
      lost,
      duplicates,
      untruthful5xx: untruthful5xx + Math.max(0, extra),
      storedAnswers: rows.length,
      ackedAnswers,
      participants,
    };
  } finally {
    store.close();
  }
}

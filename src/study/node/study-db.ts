/**
 * The study's SQLite database (sql.js, in memory): its tables, the rows each event adds, and the reads
 * (the participant index, the counts, the export). Its statements are compiled once and kept until it
 * is closed.
 */
import initSqlJs, { type Database, type SqlValue, type Statement } from 'sql.js';
import { type IndexedResponse, ParticipantIndex, participantFromRow } from './participant-index.ts';
import type { ParticipantRow, StudyEvent } from './study-events.ts';

export interface ExportRow {
  participant: number;
  simulated: boolean;
  age: number | null;
  gender: string | null;
  pattern: number;
  finished: boolean;
  trial: number;
  sampleId: string;
  shown: string;
  plays: number;
  elapsedMs: number;
  serverElapsedMs: number;
  /** The answer came sooner (server clock) than the clip lasts: it cannot have been watched through. */
  tooFast: boolean;
  question: string;
  stimulusId: string;
  condition: string;
  value: number | null;
  answeredAt: string;
}

const SCHEMA = `
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS participants (
  id INTEGER PRIMARY KEY, token_hash TEXT NOT NULL UNIQUE, pattern INTEGER NOT NULL, assignment TEXT NOT NULL,
  created_at TEXT NOT NULL, finished_at TEXT, completion_code TEXT, age INTEGER, gender TEXT,
  simulated INTEGER NOT NULL DEFAULT 0);
CREATE TABLE IF NOT EXISTS responses (
  participant_id INTEGER NOT NULL REFERENCES participants(id), trial INTEGER NOT NULL, sample_id TEXT NOT NULL,
  stimuli TEXT NOT NULL, plays INTEGER NOT NULL, elapsed_ms INTEGER NOT NULL, server_elapsed_ms INTEGER NOT NULL,
  duration_ms INTEGER NOT NULL, created_at TEXT NOT NULL,
  PRIMARY KEY (participant_id, trial));
CREATE TABLE IF NOT EXISTS answers (
  participant_id INTEGER NOT NULL, trial INTEGER NOT NULL, question TEXT NOT NULL, stimulus_id TEXT NOT NULL,
  condition TEXT NOT NULL, value INTEGER, PRIMARY KEY (participant_id, trial, question));
`;

/**
 * The in-memory database keeps its rollback journal in memory too (not as a file in the WASM file
 * system, created, written and deleted by every transaction): the durable record is the study's own
 * journal, and a crash loses the in-memory database whatever its journal mode. One connection only, so
 * it holds its lock (no hot-journal check and schema re-read at every transaction).
 */
const PRAGMAS =
  'PRAGMA journal_mode = MEMORY; PRAGMA synchronous = OFF; PRAGMA temp_store = MEMORY; PRAGMA locking_mode = EXCLUSIVE;';

function prepareDb(db: Database): Database {
  db.exec(PRAGMAS);
  db.exec(SCHEMA);
  return db;
}

let sqlPromise: ReturnType<typeof initSqlJs> | null = null;
export type SqlModule = Awaited<ReturnType<typeof initSqlJs>>;

/** sql.js, loaded once. */
export function loadSql(): Promise<SqlModule> {
  sqlPromise ??= initSqlJs();
  return sqlPromise;
}

export class StudyDb {
  private readonly stmts = new Map<string, Statement>();

  private constructor(private readonly db: Database) {}

  /** A database from a file's bytes (or a new one), with the pragmas and the tables. */
  static open(sql: SqlModule, bytes: Uint8Array | null): StudyDb {
    return new StudyDb(prepareDb(bytes ? new sql.Database(bytes) : new sql.Database()));
  }

  meta(): Record<string, string> {
    const out: Record<string, string> = {};
    const r = this.db.exec('SELECT key, value FROM meta');
    for (const [k, v] of r[0]?.values ?? []) out[String(k)] = String(v);
    return out;
  }

  setMeta(key: string, value: string): void {
    this.run(
      'INSERT INTO meta(key, value) VALUES (?, ?) ON CONFLICT(key) DO UPDATE SET value = excluded.value',
      [key, value],
    );
  }

  /** An event's rows (inside the caller's transaction). */
  apply(ev: StudyEvent): void {
    if (ev.type === 'participant') {
      const r = ev.row;
      this.run(
        'INSERT INTO participants(id, token_hash, pattern, assignment, created_at, age, gender, simulated) VALUES (?,?,?,?,?,?,?,?)',
        [
          r.id,
          r.tokenHash,
          r.pattern,
          JSON.stringify(r.assignment),
          r.createdAt,
          r.age,
          r.gender,
          r.simulated ? 1 : 0,
        ],
      );
    } else if (ev.type === 'response') {
      const x = ev.response;
      this.run(
        'INSERT INTO responses(participant_id, trial, sample_id, stimuli, plays, elapsed_ms, server_elapsed_ms, duration_ms, created_at) VALUES (?,?,?,?,?,?,?,?,?)',
        [
          x.participant,
          x.trial,
          x.sampleId,
          JSON.stringify(x.stimuli),
          x.plays,
          x.elapsedMs,
          x.serverElapsedMs,
          x.durationMs,
          ev.at,
        ],
      );
      // One statement for all of the trial's answers (a step through the WASM boundary each).
      if (x.answers.length > 0)
        this.run(
          `INSERT INTO answers(participant_id, trial, question, stimulus_id, condition, value) VALUES ${x.answers.map(() => '(?,?,?,?,?,?)').join(',')}`,
          x.answers.flatMap((a) => [x.participant, x.trial, a.question, a.stimulusId, a.condition, a.value]),
        );
    } else {
      this.run('UPDATE participants SET finished_at = ?, completion_code = ? WHERE id = ?', [
        ev.at,
        ev.completionCode,
        ev.participant,
      ]);
    }
  }

  /** The in-memory index of the participants, read from the tables. */
  readIndex(): ParticipantIndex {
    const index = new ParticipantIndex();
    for (const r of this.rows<Record<string, SqlValue>>('SELECT * FROM participants ORDER BY id'))
      index.addParticipant(participantFromRow(r));
    const saved = new Map<string, IndexedResponse & { participant: number; trial: number }>();
    for (const r of this.rows<{
      participant_id: number;
      trial: number;
      stimuli: string;
      created_at: string;
    }>('SELECT participant_id, trial, stimuli, created_at FROM responses'))
      saved.set(`${r.participant_id}:${r.trial}`, {
        participant: r.participant_id,
        trial: r.trial,
        stimuli: JSON.parse(r.stimuli) as string[],
        answers: {},
        at: r.created_at,
      });
    for (const a of this.rows<{
      participant_id: number;
      trial: number;
      question: string;
      stimulus_id: string;
      value: number | null;
    }>('SELECT participant_id, trial, question, stimulus_id, value FROM answers')) {
      const x = saved.get(`${a.participant_id}:${a.trial}`);
      if (x) x.answers[a.question] = a.value ?? a.stimulus_id;
    }
    for (const { participant, trial, ...x } of saved.values()) index.addResponse(participant, trial, x);
    return index;
  }

  participants(): ParticipantRow[] {
    return this.rows<Record<string, SqlValue>>('SELECT * FROM participants ORDER BY id').map((r) =>
      participantFromRow(r),
    );
  }

  counts(): { participants: number; finished: number; responses: number; answers: number } {
    const one = (sql: string) => Number(this.db.exec(sql)[0]?.values[0][0] ?? 0);
    return {
      participants: one('SELECT COUNT(*) FROM participants'),
      finished: one('SELECT COUNT(*) FROM participants WHERE finished_at IS NOT NULL'),
      responses: one('SELECT COUNT(*) FROM responses'),
      answers: one('SELECT COUNT(*) FROM answers'),
    };
  }

  /** One row per answer, joined with its participant and trial (the export). */
  exportRows(): ExportRow[] {
    return this.rows<Record<string, SqlValue>>(
      `SELECT p.id AS participant, p.simulated, p.age, p.gender, p.pattern, p.finished_at, a.trial, r.sample_id,
              r.stimuli, r.plays, r.elapsed_ms, r.server_elapsed_ms, r.duration_ms, a.question, a.stimulus_id, a.condition, a.value, r.created_at
         FROM answers a JOIN responses r ON r.participant_id = a.participant_id AND r.trial = a.trial
         JOIN participants p ON p.id = a.participant_id ORDER BY p.id, a.trial, a.question`,
    ).map((r) => ({
      participant: Number(r.participant),
      simulated: Number(r.simulated) === 1,
      age: r.age === null ? null : Number(r.age),
      gender: r.gender === null ? null : String(r.gender),
      pattern: Number(r.pattern),
      finished: r.finished_at !== null,
      trial: Number(r.trial),
      sampleId: String(r.sample_id),
      shown: (JSON.parse(String(r.stimuli)) as string[]).join(' '),
      plays: Number(r.plays),
      elapsedMs: Number(r.elapsed_ms),
      serverElapsedMs: Number(r.server_elapsed_ms),
      tooFast: Number(r.server_elapsed_ms) < Number(r.duration_ms),
      question: String(r.question),
      stimulusId: String(r.stimulus_id),
      condition: String(r.condition),
      value: r.value === null ? null : Number(r.value),
      answeredAt: String(r.created_at),
    }));
  }

  /** The database file's bytes. */
  export(): Uint8Array {
    return this.db.export();
  }

  /** Closes the connection (its statements with it). */
  close(): void {
    this.db.close();
    this.stmts.clear();
  }

  /**
   * The prepared statement of `sql`, compiled once (compiling costs more than running one). sql.js
   * (1.17, pinned) exports through SQLite's backup API, which leaves the connection and its statements
   * as they are; closing frees them: close() drops them then.
   */
  private stmt(sql: string): Statement {
    let st = this.stmts.get(sql);
    if (!st) {
      st = this.db.prepare(sql);
      this.stmts.set(sql, st);
    }
    return st;
  }

  run(sql: string, params: SqlValue[]): void {
    const st = this.stmt(sql);
    try {
      st.run(params);
    } finally {
      st.reset();
    }
  }

  rows<T>(sql: string, params: SqlValue[] = []): T[] {
    const st = this.stmt(sql);
    try {
      st.bind(params);
      const out: T[] = [];
      while (st.step()) out.push(st.getAsObject() as T);
      return out;
    } finally {
      st.reset();
    }
  }
}

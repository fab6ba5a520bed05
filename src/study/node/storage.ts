/**
 * Study storage: SQLite in WASM (sql.js, no native build) held in memory, with an append-only journal
 * as the durable record. Every change is an event appended to `<study>/journal.jsonl` and fsynced
 * before it is acknowledged (`durable()`; the changes of concurrent requests share one fsync): one
 * line per change, so a write costs the same in a study of 10 or 10,000 participants. The whole database is written to `<study>/responses.sqlite` (write-temp + fsync + rename,
 * never torn) as a snapshot in the background, at most every `snapshotMs` while changes wait, and on
 * close; on open, journal events newer than the snapshot's last sequence number are replayed, so a crash
 * at any point loses nothing acknowledged. (node:sqlite needs Node 22; better-sqlite3 fetches its
 * prebuilt binary from GitHub, which an npm-registry-only CI cannot reach.)
 * Under faults the answer stays truthful: a change whose journal line could not be written is undone
 * and the error thrown (nothing kept); a failed fsync undoes every change since the last durable one
 * (journal cut back, state reloaded) and durable() rejects; a snapshot that cannot be written is logged and retried, the
 * journal still holding its changes. A torn journal line, never acknowledged, is skipped on reading.
 * Without a journal (`journal: null`) every change writes the whole file before it is acknowledged.
 * The reads a request makes come from an in-memory index (participant-index.ts), not from queries.
 * Stored: participant number, a SHA-256 hash of the token (not the token), the assignment, optional age
 * and gender, timestamps, and the answers. No IP address, user agent or free text.
 */
import { existsSync, readFileSync, statSync, truncateSync } from 'node:fs';
import initSqlJs, { type Database, type SqlValue, type Statement } from 'sql.js';
import type { Assignment } from '../assignment.ts';
import type { ConditionId } from '../manifest.ts';
import type { QuestionId } from '../questions.ts';
import {
  appendLineSync,
  FileSyncer,
  syncFileSync,
  writeFileAtomic,
  writeFileAtomicSync,
} from './atomic-file.ts';
import { type IndexedResponse, ParticipantIndex, participantFromRow } from './participant-index.ts';

export const SCHEMA_VERSION = 1;

/** Longest a journalled change waits before a background snapshot of the database file (ms). */
export const DEFAULT_SNAPSHOT_MS = 5000;

export type Gender = 'female' | 'male' | 'other' | 'undisclosed';

export interface ParticipantRow {
  id: number;
  tokenHash: string;
  pattern: number;
  assignment: Assignment;
  createdAt: string;
  finishedAt: string | null;
  completionCode: string | null;
  age: number | null;
  gender: Gender | null;
  simulated: boolean;
}

export interface AnswerInput {
  question: QuestionId;
  stimulusId: string;
  condition: ConditionId;
  value: number | null;
}

export interface ResponseInput {
  participant: number;
  trial: number;
  sampleId: string;
  stimuli: string[];
  plays: number;
  elapsedMs: number;
  /** Server clock: ms since the participant's previous accepted event (session start or last answer). */
  serverElapsedMs: number;
  /** The clip's duration, ms (for the too-fast flag). */
  durationMs: number;
  answers: AnswerInput[];
}

type StudyEvent =
  | {
      seq: number;
      at: string;
      type: 'participant';
      row: Omit<ParticipantRow, 'finishedAt' | 'completionCode'>;
    }
  | { seq: number; at: string; type: 'response'; response: ResponseInput }
  | { seq: number; at: string; type: 'finish'; participant: number; completionCode: string };

type NewEvent = StudyEvent extends infer E
  ? E extends StudyEvent
    ? Omit<E, 'seq' | 'at'> & { at?: string }
    : never
  : never;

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
type SqlModule = Awaited<ReturnType<typeof initSqlJs>>;

export class StudyStore {
  /** Opened for reading (analysis next to a running server): never writes the file or the journal. */
  private readOnly = false;
  private persisted: Uint8Array | null = null;
  /** Sequence number of the last change (meta.last_seq is set to it in every export of the file). */
  private seq = 0;
  /** Journalled changes the database file does not hold yet. */
  private unsnapshotted = 0;
  private snapshotTimer: ReturnType<typeof setTimeout> | null = null;
  private snapshotting: Promise<void> | null = null;
  /** Bumped by every synchronous write of the file, so an older background snapshot never replaces it. */
  private fileGeneration = 0;
  private readonly stmts = new Map<string, Statement>();
  /** The per-request reads, in memory; built on first use, dropped whenever the database is reloaded. */
  private index: ParticipantIndex | null = null;
  private snapshotFailing = false;
  // Group commit: journal lines are written at once and fsynced together by durable(). `written` and
  // `synced` count lines; `syncedSize`/`syncedSeq` are the journal's length and last event when the
  // last fsync began.
  private written = 0;
  private synced = 0;
  private syncedSize = 0;
  private syncedSeq = 0;
  private syncing: Promise<void> | null = null;
  /** The journal's length after this store's last append (it ends with a line break there). */
  private journalEnd = -1;
  /** The journal's fsync: injected (tests), or through a kept-open descriptor. */
  private fsync: ((file: string) => Promise<void>) | null = null;
  private syncer: FileSyncer | null = null;
  private closed = false;
  snapshotMs = DEFAULT_SNAPSHOT_MS;
  private constructor(
    private db: Database,
    private readonly sql: SqlModule,
    readonly file: string,
    readonly journal: string | null,
    /** Journal events replayed on open (those the database file's snapshot did not hold yet). */
    public replayed: number,
    /** Where storage failures are reported (they are also thrown when nothing was kept). */
    readonly log: (message: string) => void,
  ) {}

  /** Opens (or creates) the store; `journal: null` turns the journal off. */
  static async open(
    file: string,
    options: {
      journal?: string | null;
      study?: string;
      manifestDigest?: string;
      readOnly?: boolean;
      log?: (message: string) => void;
      /** Longest a journalled change waits for the background snapshot (ms). */
      snapshotMs?: number;
      /** The journal's fsync (tests inject failures); default atomic-file.ts FileSyncer. */
      fsync?: (file: string) => Promise<void>;
    } = {},
  ): Promise<StudyStore> {
    sqlPromise ??= initSqlJs();
    const SQL = await sqlPromise;
    const db = prepareDb(existsSync(file) ? new SQL.Database(readFileSync(file)) : new SQL.Database());
    const journal =
      options.journal === undefined ? `${file.replace(/\.sqlite$/, '')}.journal.jsonl` : options.journal;
    const log = options.log ?? ((m: string) => console.error(`study storage: ${m}`));
    const store = new StudyStore(db, SQL, file, journal, 0, log);
    if (options.snapshotMs !== undefined) store.snapshotMs = options.snapshotMs;
    if (options.fsync) store.fsync = options.fsync;
    const meta = store.meta();
    store.seq = Number(meta.last_seq ?? 0);
    if (options.study) {
      if (meta.study && meta.study !== options.study)
        throw new Error(`${file} belongs to study "${meta.study}", not "${options.study}"`);
      if (!meta.study) store.setMeta('study', options.study);
    }
    if (options.manifestDigest) {
      // Answers refer to stimulus ids: a database must never be reused with a re-prepared manifest.
      if (meta.manifest && meta.manifest !== options.manifestDigest)
        throw new Error(
          `${file} holds answers to another version of the study's stimuli (manifest changed since); prepare a new study folder or move the database away`,
        );
      if (!meta.manifest && !options.readOnly) store.setMeta('manifest', options.manifestDigest);
    }
    if (!meta.schema) store.setMeta('schema', String(SCHEMA_VERSION));
    store.replayed = journal && existsSync(journal) ? store.replay(journal, options.readOnly ?? false) : 0;
    store.syncedSeq = store.seq;
    store.syncedSize = journal && existsSync(journal) ? statSync(journal).size : 0;
    if (options.readOnly) store.readOnly = true;
    // A server's first request should not pay for reading every participant.
    else if (store.journal) void store.idx;
    if (!options.readOnly)
      try {
        store.persist();
      } catch (e) {
        if (!journal) throw e;
        // The journal holds every change: the study opens, and the file is retried with the next change.
        store.log(
          `${file}: not written at open (${(e as Error).message}); the journal ${journal} holds every change`,
        );
        store.unsnapshotted = Math.max(1, store.replayed);
      }
    return store;
  }

  private meta(): Record<string, string> {
    const out: Record<string, string> = {};
    const r = this.db.exec('SELECT key, value FROM meta');
    for (const [k, v] of r[0]?.values ?? []) out[String(k)] = String(v);
    return out;
  }

  private setMeta(key: string, value: string): void {
    this.run(
      'INSERT INTO meta(key, value) VALUES (?, ?) ON CONFLICT(key) DO UPDATE SET value = excluded.value',
      [key, value],
    );
  }

  get lastSeq(): number {
    return this.seq;
  }

  /** Journalled changes not yet in the database file (written by the next snapshot). */
  get pendingSnapshot(): number {
    return this.unsnapshotted;
  }

  private replay(journal: string, readOnly: boolean): number {
    if (!existsSync(journal)) return 0;
    const last = this.lastSeq;
    let n = 0;
    let text = readFileSync(journal, 'utf8');
    // A crash mid-append leaves a torn last line (never acknowledged): cut it off, so the next append
    // starts on a clean line.
    if (text.length > 0 && !text.endsWith('\n')) {
      const torn = text.length - text.lastIndexOf('\n') - 1;
      text = text.slice(0, text.lastIndexOf('\n') + 1);
      if (!readOnly) truncateSync(journal, Buffer.byteLength(text));
      this.log(
        `${journal}: a torn last line (${torn} characters, a write cut off by a crash, never acknowledged) ${readOnly ? 'skipped' : 'cut off'}`,
      );
    }
    for (const [i, line] of text.split('\n').entries()) {
      if (!line.trim()) continue;
      const ev = this.parseEvent(line, `${journal}: line ${i + 1}`);
      if (!ev) continue;
      if (ev.seq <= last) continue;
      this.transaction(() => this.apply(ev));
      n++;
    }
    return n;
  }

  /**
   * One journal line as an event. A line that does not parse is a write that failed part-way, which was
   * never acknowledged (the append is fsynced before an answer is): it is skipped, and when an older
   * writer glued the next event onto it, that event is read from the line's end.
   */
  private parseEvent(line: string, where: string): StudyEvent | null {
    try {
      return JSON.parse(line) as StudyEvent;
    } catch {
      // The glued event starts at one of the later "{": try them in order (damaged lines only).
      for (
        let k = line.indexOf('{', 1), tries = 0;
        k > 0 && tries < 200;
        k = line.indexOf('{', k + 1), tries++
      ) {
        let ev: StudyEvent;
        try {
          ev = JSON.parse(line.slice(k)) as StudyEvent;
        } catch {
          continue;
        }
        if (typeof ev?.seq !== 'number' || typeof ev.type !== 'string') continue;
        this.log(`${where}: a torn partial event before event ${ev.seq} dropped (it was never acknowledged)`);
        return ev;
      }
      this.log(`${where}: a torn partial event skipped (it was never acknowledged)`);
      return null;
    }
  }

  private transaction<T>(fn: () => T): T {
    const seq = this.seq;
    this.run('BEGIN', []);
    try {
      const r = fn();
      this.run('COMMIT', []);
      return r;
    } catch (e) {
      this.run('ROLLBACK', []);
      this.seq = seq;
      throw e;
    }
  }

  private apply(ev: StudyEvent): void {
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
    this.seq = ev.seq;
  }

  /**
   * Apply in memory (rolled back on error) and journal it (fsynced): only then is it acknowledged. The
   * database file follows in the background; without a journal it is written here.
   */
  private commit(ev: NewEvent): void {
    if (this.readOnly) throw new Error(`${this.file} is open read-only`);
    if (this.closed) throw new Error(`${this.file} is closed`);
    const full = { ...ev, seq: this.seq + 1, at: ev.at ?? new Date().toISOString() } as StudyEvent;
    // The journal line is written inside the transaction: if it cannot be written, nothing changes.
    try {
      this.transaction(() => {
        this.apply(full);
        if (this.journal)
          this.journalEnd = appendLineSync(this.journal, JSON.stringify(full), {
            sync: false,
            cleanEnd: this.journalEnd,
          });
      });
    } catch (e) {
      this.log(`event ${full.seq} (${full.type}) not saved: ${(e as Error).message}`);
      throw e;
    }
    this.indexEvent(full);
    if (this.journal) {
      this.written++;
      this.unsnapshotted++;
      this.scheduleSnapshot();
      return;
    }
    try {
      this.persist();
    } catch (e) {
      // Without a journal nothing durable holds the change: undo it, so the caller reports it unsaved.
      this.reload();
      this.log(`${this.file}: not updated (${(e as Error).message}); event ${full.seq} undone`);
      throw e;
    }
  }

  /**
   * Resolves once every change made so far is on disk (its journal line fsynced); a change is
   * acknowledged only then. Changes made by concurrent requests share one fsync (group commit). If the
   * fsync fails, every change since the last durable one is undone (journal cut back, state reloaded
   * from the database file and the journal) and this rejects: the caller reports it unsaved.
   */
  durable(): Promise<void> {
    if (!this.journal || this.synced >= this.written) return Promise.resolve();
    return this.syncUpTo(this.written);
  }

  private async syncUpTo(target: number): Promise<void> {
    while (this.synced < target) {
      this.syncing ??= this.syncOnce().finally(() => {
        this.syncing = null;
      });
      await this.syncing;
    }
  }

  private async syncOnce(): Promise<void> {
    const journal = this.journal as string;
    const upTo = this.written;
    const seq = this.seq;
    const size = existsSync(journal) ? statSync(journal).size : 0;
    try {
      if (this.fsync) await this.fsync(journal);
      else {
        this.syncer ??= new FileSyncer(journal);
        await this.syncer.sync();
      }
    } catch (e) {
      this.undoUnsynced(e as Error);
      throw e;
    }
    this.synced = Math.max(this.synced, upTo);
    this.syncedSeq = seq;
    this.syncedSize = size;
  }

  /** After a failed fsync: back to the last durable state, on disk and in memory. */
  private undoUnsynced(e: Error): void {
    const journal = this.journal as string;
    this.log(
      `${journal}: fsync failed (${e.message}); events ${this.syncedSeq + 1}..${this.seq} undone (never acknowledged)`,
    );
    try {
      truncateSync(journal, this.syncedSize);
    } catch {
      // Left as it is: the next open replays those lines.
    }
    this.db.close();
    this.forgetStatements();
    this.db = prepareDb(
      existsSync(this.file) ? new this.sql.Database(readFileSync(this.file)) : new this.sql.Database(),
    );
    this.index = null;
    this.seq = Number(this.meta().last_seq ?? 0);
    this.replay(journal, false);
    this.written = this.synced;
    this.unsnapshotted = Math.max(1, this.unsnapshotted);
  }

  private scheduleSnapshot(): void {
    if (this.snapshotTimer || this.snapshotting || this.closed) return;
    this.snapshotTimer = setTimeout(() => {
      this.snapshotTimer = null;
      this.snapshotting = this.snapshot().finally(() => {
        this.snapshotting = null;
        if (this.unsnapshotted > 0) this.scheduleSnapshot();
      });
    }, this.snapshotMs);
    this.snapshotTimer.unref?.();
  }

  /**
   * Writes the database file from memory without blocking requests on the disk (the copy out of the
   * WASM heap is synchronous, the write, fsync and rename are not). A failure is logged and retried
   * later: the journal holds every change meanwhile.
   */
  private async snapshot(): Promise<void> {
    // Only a durable state is written to the file (an fsync failure may still undo the rest).
    if (this.closed || this.unsnapshotted === 0 || this.synced < this.written) return;
    const n = this.unsnapshotted;
    const seq = this.seq;
    const gen = this.fileGeneration;
    const bytes = this.exportDb();
    try {
      const written = await writeFileAtomic(this.file, bytes, () => gen === this.fileGeneration);
      if (!written) return;
      this.unsnapshotted -= n;
      if (this.snapshotFailing) this.log(`${this.file}: written again (up to event ${seq})`);
      this.snapshotFailing = false;
    } catch (e) {
      if (!this.snapshotFailing)
        this.log(
          `${this.file}: not updated (${(e as Error).message}); events up to ${seq} are kept in ${this.journal} and replayed on the next open; retrying every ${this.snapshotMs / 1000} s`,
        );
      this.snapshotFailing = true;
    }
  }

  /** Makes every change durable and writes the snapshot now (after one in flight); failures are logged. */
  async flush(): Promise<void> {
    await this.durable();
    await this.snapshotting;
    if (this.snapshotTimer) clearTimeout(this.snapshotTimer);
    this.snapshotTimer = null;
    await this.snapshot();
  }

  /** The database file's bytes, with the sequence number of the last change they hold. */
  private exportDb(): Uint8Array {
    this.setMeta('last_seq', String(this.seq));
    return this.db.export();
  }

  /** Back to the last state that was persisted. */
  private reload(): void {
    this.db.close();
    this.forgetStatements();
    this.db = prepareDb(this.persisted ? new this.sql.Database(this.persisted) : new this.sql.Database());
    this.index = null;
    this.seq = Number(this.meta().last_seq ?? 0);
  }

  /** Writes the database file now (synchronously); throws when it cannot. */
  persist(): void {
    const bytes = this.exportDb();
    this.fileGeneration++;
    writeFileAtomicSync(this.file, bytes);
    this.unsnapshotted = 0;
    // Without a journal these bytes are what a failed write falls back to.
    if (!this.journal) this.persisted = bytes;
  }

  /**
   * The prepared statement of `sql`, compiled once (compiling costs more than running one). sql.js
   * (1.17, pinned) exports through SQLite's backup API, which leaves the connection and its statements
   * as they are; closing frees them: `forgetStatements()` drops them then.
   */
  private stmt(sql: string): Statement {
    let st = this.stmts.get(sql);
    if (!st) {
      st = this.db.prepare(sql);
      this.stmts.set(sql, st);
    }
    return st;
  }

  private forgetStatements(): void {
    this.stmts.clear();
  }

  private run(sql: string, params: SqlValue[]): void {
    const st = this.stmt(sql);
    try {
      st.run(params);
    } finally {
      st.reset();
    }
  }

  private rows<T>(sql: string, params: SqlValue[] = []): T[] {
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

  /** The in-memory index of the participants (built from the database on first use). */
  private get idx(): ParticipantIndex {
    if (!this.index) {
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
      this.index = index;
    }
    return this.index;
  }

  /** A committed change into the index (when it is built; else it is read from the database later). */
  private indexEvent(ev: StudyEvent): void {
    const index = this.index;
    if (!index) return;
    if (ev.type === 'participant')
      index.addParticipant({ ...ev.row, finishedAt: null, completionCode: null });
    else if (ev.type === 'response') {
      const answers: Record<string, string | number> = {};
      for (const a of ev.response.answers) answers[a.question] = a.value ?? a.stimulusId;
      index.addResponse(ev.response.participant, ev.response.trial, {
        stimuli: [...ev.response.stimuli],
        answers,
        at: ev.at,
      });
    } else index.finish(ev.participant, ev.at, ev.completionCode);
  }

  nextParticipantId(): number {
    return this.idx.nextId;
  }

  addParticipant(row: Omit<ParticipantRow, 'finishedAt' | 'completionCode'>): void {
    this.commit({ type: 'participant', row, at: row.createdAt });
  }

  participantByTokenHash(hash: string): ParticipantRow | null {
    return this.idx.byTokenHash(hash);
  }

  participants(): ParticipantRow[] {
    return this.rows<Record<string, SqlValue>>('SELECT * FROM participants ORDER BY id').map((r) =>
      participantFromRow(r),
    );
  }

  /**
   * Participants per counterbalancing pattern that count towards balance: finished, or started less
   * than `activeMs` ago (still watching). Abandoned sessions stop counting, so their pattern is refilled.
   */
  patternCounts(patterns: number, nowMs: number, activeMs: number): number[] {
    return this.idx.patternCounts(patterns, new Date(nowMs - activeMs).toISOString());
  }

  /** The saved response of a trial (stimuli + answers), for idempotency checks. */
  response(
    participant: number,
    trial: number,
  ): { stimuli: string[]; answers: Record<string, string | number> } | null {
    const r = this.idx.response(participant, trial);
    return r ? { stimuli: [...r.stimuli], answers: { ...r.answers } } : null;
  }

  /** Time (ISO) of the participant's last accepted event: session start or latest answer. */
  lastActivity(participant: number): string {
    return this.idx.lastActivity(participant) ?? new Date(0).toISOString();
  }

  answeredTrials(participant: number): number[] {
    return this.idx.answeredTrials(participant);
  }

  saveResponse(x: ResponseInput, at?: string): void {
    this.commit({ type: 'response', response: x, at });
  }

  finish(participant: number, completionCode: string, at?: string): void {
    this.commit({ type: 'finish', participant, completionCode, at });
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

  /**
   * Writes the last snapshot (when changes wait for one) and closes. A snapshot that cannot be written
   * is logged: the journal holds those changes and the next open replays them.
   */
  close(): void {
    if (this.closed) return;
    if (this.snapshotTimer) clearTimeout(this.snapshotTimer);
    this.snapshotTimer = null;
    if (this.journal && this.synced < this.written)
      try {
        syncFileSync(this.journal);
        this.synced = this.written;
      } catch (e) {
        this.log(`${this.journal}: fsync at close failed (${(e as Error).message})`);
      }
    if (!this.readOnly && this.unsnapshotted > 0)
      try {
        this.persist();
      } catch (e) {
        this.log(
          `${this.file}: not updated at close (${(e as Error).message}); the journal ${this.journal} holds every change and is replayed on the next open`,
        );
      }
    this.closed = true;
    this.syncer?.close();
    this.db.close();
    this.forgetStatements();
  }
}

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
 * The tables and their queries are in study-db.ts, the events and journal lines in study-events.ts.
 * Stored: participant number, a SHA-256 hash of the token (not the token), the assignment, optional age
 * and gender, timestamps, and the answers. No IP address, user agent or free text.
 */
import { existsSync, readFileSync, statSync, truncateSync } from 'node:fs';
import {
  appendLineSync,
  FileSyncer,
  syncFileSync,
  writeFileAtomic,
  writeFileAtomicSync,
} from './atomic-file.ts';
import type { ParticipantIndex } from './participant-index.ts';
import { type ExportRow, loadSql, type SqlModule, StudyDb } from './study-db.ts';
import {
  type NewEvent,
  type ParticipantRow,
  type ResponseInput,
  readJournal,
  type StudyEvent,
} from './study-events.ts';

export type { ExportRow } from './study-db.ts';
export type { AnswerInput, Gender, ParticipantRow, ResponseInput } from './study-events.ts';

export const SCHEMA_VERSION = 1;

/** Longest a journalled change waits before a background snapshot of the database file (ms). */
export const DEFAULT_SNAPSHOT_MS = 5000;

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
    private db: StudyDb,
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
    const SQL = await loadSql();
    const db = StudyDb.open(SQL, existsSync(file) ? readFileSync(file) : null);
    const journal =
      options.journal === undefined ? `${file.replace(/\.sqlite$/, '')}.journal.jsonl` : options.journal;
    const log = options.log ?? ((m: string) => console.error(`study storage: ${m}`));
    const store = new StudyStore(db, SQL, file, journal, 0, log);
    if (options.snapshotMs !== undefined) store.snapshotMs = options.snapshotMs;
    if (options.fsync) store.fsync = options.fsync;
    const meta = store.db.meta();
    store.seq = Number(meta.last_seq ?? 0);
    if (options.study) {
      if (meta.study && meta.study !== options.study)
        throw new Error(`${file} belongs to study "${meta.study}", not "${options.study}"`);
      if (!meta.study) store.db.setMeta('study', options.study);
    }
    if (options.manifestDigest) {
      // Answers refer to stimulus ids: a database must never be reused with a re-prepared manifest.
      if (meta.manifest && meta.manifest !== options.manifestDigest)
        throw new Error(
          `${file} holds answers to another version of the study's stimuli (manifest changed since); prepare a new study folder or move the database away`,
        );
      if (!meta.manifest && !options.readOnly) store.db.setMeta('manifest', options.manifestDigest);
    }
    if (!meta.schema) store.db.setMeta('schema', String(SCHEMA_VERSION));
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
    for (const ev of readJournal(journal, readOnly, this.log)) {
      if (ev.seq <= last) continue;
      this.transaction(() => this.apply(ev));
      n++;
    }
    return n;
  }

  private transaction<T>(fn: () => T): T {
    const seq = this.seq;
    this.db.run('BEGIN', []);
    try {
      const r = fn();
      this.db.run('COMMIT', []);
      return r;
    } catch (e) {
      this.db.run('ROLLBACK', []);
      this.seq = seq;
      throw e;
    }
  }

  private apply(ev: StudyEvent): void {
    this.db.apply(ev);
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
    this.db = StudyDb.open(this.sql, existsSync(this.file) ? readFileSync(this.file) : null);
    this.index = null;
    this.seq = Number(this.db.meta().last_seq ?? 0);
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
    this.db.setMeta('last_seq', String(this.seq));
    return this.db.export();
  }

  /** Back to the last state that was persisted. */
  private reload(): void {
    this.db.close();
    this.db = StudyDb.open(this.sql, this.persisted);
    this.index = null;
    this.seq = Number(this.db.meta().last_seq ?? 0);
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

  /** The in-memory index of the participants (built from the database on first use). */
  private get idx(): ParticipantIndex {
    this.index ??= this.db.readIndex();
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
    return this.db.participants();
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
    return this.db.counts();
  }

  /** One row per answer, joined with its participant and trial (the export). */
  exportRows(): ExportRow[] {
    return this.db.exportRows();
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
  }
}

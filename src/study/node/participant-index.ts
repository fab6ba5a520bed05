/**
 * The participants of a study and their answered trials, held in plain maps beside the database: the
 * reads every request makes (token lookup, answered trials, the last activity, a trial's saved answer,
 * pattern balance) cost a map lookup instead of a query through the WASM SQLite, whatever the study's
 * size. Built from the database once and kept in step by the store after each committed change; the
 * store throws it away whenever its database is reloaded.
 */
import type { Assignment } from '../assignment.ts';
import type { Gender, ParticipantRow } from './storage.ts';

export interface IndexedResponse {
  stimuli: string[];
  /** Per question: the rating, or the chosen stimulus id (as stored: value ?? stimulus id). */
  answers: Record<string, string | number>;
  /** When it was saved (ISO). */
  at: string;
}

interface Entry {
  row: ParticipantRow;
  responses: Map<number, IndexedResponse>;
  /** ISO time of the latest of the session start and its saved answers. */
  lastActivity: string;
}

export class ParticipantIndex {
  private readonly byId = new Map<number, Entry>();
  private readonly byHash = new Map<string, Entry>();
  /** Finished participants per pattern (they always count towards balance). */
  private readonly finishedPerPattern: number[] = [];
  /** Unfinished participants: they count while they are recent, so only these are looked through. */
  private readonly unfinished = new Set<Entry>();
  private maxId = 0;

  get nextId(): number {
    return this.maxId + 1;
  }

  addParticipant(row: ParticipantRow): void {
    const e: Entry = { row, responses: new Map(), lastActivity: row.createdAt };
    this.byId.set(row.id, e);
    this.byHash.set(row.tokenHash, e);
    this.maxId = Math.max(this.maxId, row.id);
    if (row.finishedAt === null) this.unfinished.add(e);
    else this.finishedPerPattern[row.pattern] = (this.finishedPerPattern[row.pattern] ?? 0) + 1;
  }

  addResponse(participant: number, trial: number, r: IndexedResponse): void {
    const e = this.byId.get(participant);
    if (!e) return;
    e.responses.set(trial, r);
    if (r.at > e.lastActivity) e.lastActivity = r.at;
  }

  finish(participant: number, at: string, completionCode: string): void {
    const e = this.byId.get(participant);
    if (!e) return;
    const wasOpen = e.row.finishedAt === null;
    // A new row object: rows handed out earlier stay as they were read.
    e.row = { ...e.row, finishedAt: at, completionCode };
    if (wasOpen) {
      this.unfinished.delete(e);
      this.finishedPerPattern[e.row.pattern] = (this.finishedPerPattern[e.row.pattern] ?? 0) + 1;
    }
  }

  byTokenHash(hash: string): ParticipantRow | null {
    return this.byHash.get(hash)?.row ?? null;
  }

  response(participant: number, trial: number): IndexedResponse | null {
    return this.byId.get(participant)?.responses.get(trial) ?? null;
  }

  answeredTrials(participant: number): number[] {
    const e = this.byId.get(participant);
    return e ? [...e.responses.keys()].sort((a, b) => a - b) : [];
  }

  lastActivity(participant: number): string | null {
    return this.byId.get(participant)?.lastActivity ?? null;
  }

  /** Per pattern: finished participants plus unfinished ones created at or after `since` (ISO). */
  patternCounts(patterns: number, since: string): number[] {
    const counts = Array.from({ length: patterns }, (_, p) => this.finishedPerPattern[p] ?? 0);
    for (const e of this.unfinished)
      if (e.row.createdAt >= since && e.row.pattern < patterns) counts[e.row.pattern]++;
    return counts;
  }
}

/** A participant as the database row gives it (assignment as JSON text). */
export function participantFromRow(r: Record<string, unknown>): ParticipantRow {
  return {
    id: Number(r.id),
    tokenHash: String(r.token_hash),
    pattern: Number(r.pattern),
    assignment: JSON.parse(String(r.assignment)) as Assignment,
    createdAt: String(r.created_at),
    finishedAt: r.finished_at === null ? null : String(r.finished_at),
    completionCode: r.completion_code === null ? null : String(r.completion_code),
    age: r.age === null ? null : Number(r.age),
    gender: r.gender === null ? null : (String(r.gender) as Gender),
    simulated: Number(r.simulated) === 1,
  };
}

/**
 * A study's changes as events: one journal line each (storage.ts appends them and replays them on open).
 * What is stored of a participant and a trial: no IP address, user agent or free text.
 */
import { readFileSync, truncateSync } from 'node:fs';
import type { Assignment } from '../assignment.ts';
import type { ConditionId } from '../manifest.ts';
import type { QuestionId } from '../questions.ts';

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

export type StudyEvent =
  | {
      seq: number;
      at: string;
      type: 'participant';
      row: Omit<ParticipantRow, 'finishedAt' | 'completionCode'>;
    }
  | { seq: number; at: string; type: 'response'; response: ResponseInput }
  | { seq: number; at: string; type: 'finish'; participant: number; completionCode: string };

export type NewEvent = StudyEvent extends infer E
  ? E extends StudyEvent
    ? Omit<E, 'seq' | 'at'> & { at?: string }
    : never
  : never;

/**
 * The journal's events in order. A crash mid-append leaves a torn last line (never acknowledged): it is
 * cut off (left in place when `readOnly`), so the next append starts on a clean line.
 */
export function readJournal(
  journal: string,
  readOnly: boolean,
  log: (message: string) => void,
): StudyEvent[] {
  let text = readFileSync(journal, 'utf8');
  if (text.length > 0 && !text.endsWith('\n')) {
    const torn = text.length - text.lastIndexOf('\n') - 1;
    text = text.slice(0, text.lastIndexOf('\n') + 1);
    if (!readOnly) truncateSync(journal, Buffer.byteLength(text));
    log(
      `${journal}: a torn last line (${torn} characters, a write cut off by a crash, never acknowledged) ${readOnly ? 'skipped' : 'cut off'}`,
    );
  }
  const out: StudyEvent[] = [];
  for (const [i, line] of text.split('\n').entries()) {
    if (!line.trim()) continue;
    const ev = parseEvent(line, `${journal}: line ${i + 1}`, log);
    if (ev) out.push(ev);
  }
  return out;
}

/**
 * One journal line as an event. A line that does not parse is a write that failed part-way, which was
 * never acknowledged (the append is fsynced before an answer is): it is skipped, and when an older
 * writer glued the next event onto it, that event is read from the line's end.
 */
export function parseEvent(line: string, where: string, log: (message: string) => void): StudyEvent | null {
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
      log(`${where}: a torn partial event before event ${ev.seq} dropped (it was never acknowledged)`);
      return ev;
    }
    log(`${where}: a torn partial event skipped (it was never acknowledged)`);
    return null;
  }
}

/**
 * The study API's shapes as zod schemas, shared by the server (which validates the request bodies,
 * strictly: unknown fields are rejected) and the page (which takes its types from here, so the two
 * cannot drift apart). What one answer may be is the design's answerSchema (designs/*.ts).
 */
import { z } from 'zod';

/** At most this many conditions (stimuli per sample) in one study. */
export const MAX_CONDITIONS = 16;

export const GENDERS = ['female', 'male', 'other', 'undisclosed'] as const;
export type Gender = (typeof GENDERS)[number];

const stimulusId = z.string().regex(/^[A-Za-z0-9_-]{1,64}$/, 'a stimulus id');

export const createSessionBody = z.strictObject({
  consent: z.literal(true, 'true (the participant must consent)'),
  age: z.int('an integer age in years').min(12).max(110).nullable().optional(),
  gender: z.enum(GENDERS).nullable().optional(),
  /** Set only by the dry-run simulator: its sessions are reported as simulated everywhere. */
  simulated: z.boolean().optional(),
});
export type CreateSessionBody = z.infer<typeof createSessionBody>;

/** One answer as sent; the design's answerSchema says which of these it accepts. */
export const answerValue = z.union([stimulusId, z.int('an integer').min(-1000).max(1000)]);

export const responseBody = z.strictObject({
  trial: z.int('an integer trial index').min(0).max(999),
  /** The stimulus ids as shown (e.g. pairwise [left, right]), checked against the assignment. */
  stimuli: z.array(stimulusId).min(1).max(MAX_CONDITIONS),
  answers: z.record(z.string().regex(/^[A-Za-z]{1,32}$/, 'a question id'), answerValue),
  /** How many times the participant started playback (the page requires a full watch first). */
  plays: z.int('an integer play count').min(1).max(10_000),
  /** Time from the trial's start to the answer, ms. */
  elapsedMs: z.int('an integer number of milliseconds').min(0).max(86_400_000),
});
export type ResponseBody = z.infer<typeof responseBody>;

/** The finish request carries nothing: an empty object (what the page sends) or no body at all. */
export const finishBody = z.strictObject({}).nullish();

// ---- replies (what the page reads; strict, so a test catches a reply that drifts from them) ----

export const studyInfo = z.strictObject({
  name: z.string(),
  design: z.string(),
  /** The page renderer for the questions (src/app/study/designs/<renderer>.ts). */
  renderer: z.string(),
  intro: z.string(),
  watchTarget: z.string(),
  stimuliPerTrial: z.int(),
  trials: z.int(),
  questions: z.array(z.strictObject({ id: z.string(), short: z.string(), text: z.string() })),
  likert: z.strictObject({ points: z.int(), labels: z.array(z.string()) }).nullable(),
  simulatedCorpus: z.boolean(),
});
export type StudyInfo = z.infer<typeof studyInfo>;

export const clientTrial = z.strictObject({
  index: z.int(),
  sampleId: z.string(),
  durationS: z.number(),
  /** The trial's sound (the first stimulus's own, or the sample's). */
  audio: z.string(),
  face: z.string(),
  stimuli: z.array(z.strictObject({ id: z.string(), motion: z.string() })),
});
export type ClientTrial = z.infer<typeof clientTrial>;

export const sessionCreated = z.strictObject({
  token: z.string(),
  participant: z.int(),
  design: z.string(),
  trials: z.array(clientTrial),
});
export type SessionCreated = z.infer<typeof sessionCreated>;

export const sessionState = z.strictObject({
  participant: z.int(),
  design: z.string(),
  trials: z.array(clientTrial),
  answered: z.array(z.int()),
  finished: z.boolean(),
  completionCode: z.string().nullable(),
});
export type SessionState = z.infer<typeof sessionState>;

export const responseSaved = z.strictObject({
  saved: z.boolean(),
  trial: z.int(),
  duplicate: z.boolean().optional(),
  answered: z.int().optional(),
});
export type ResponseSaved = z.infer<typeof responseSaved>;

export const finished = z.strictObject({ completionCode: z.string(), finished: z.boolean() });
export type Finished = z.infer<typeof finished>;

/** GET /api/admin/summary: progress of the study. */
export const adminSummary = z.strictObject({
  study: z.string(),
  design: z.string(),
  participants: z.int(),
  finished: z.int(),
  simulated: z.int(),
  responses: z.int(),
  answers: z.int(),
  /** Per condition: answers about it (a rating design: ratings of it; a choice design: choices of it). */
  conditions: z.array(
    z.strictObject({ id: z.string(), label: z.string(), answers: z.int(), finishedAnswers: z.int() }),
  ),
  /** Per sample: trials answered, and per condition how often it was shown to finished participants. */
  samples: z.array(
    z.strictObject({
      id: z.string(),
      episode: z.string(),
      trials: z.int(),
      shown: z.record(z.string(), z.int()),
    }),
  ),
  /** Likert balance (as before): ratings per clip from finished participants (rating designs only). */
  ratingsPerClip: z.record(z.string(), z.int()).optional(),
  lastAnswerAt: z.string().nullable(),
});
export type AdminSummary = z.infer<typeof adminSummary>;

/** The error body of every refused request. */
export const apiErrorBody = z.strictObject({
  error: z.string(),
  field: z.string(),
  expected: z.string(),
  found: z.string().optional(),
  message: z.string(),
});
export type ApiErrorBody = z.infer<typeof apiErrorBody>;

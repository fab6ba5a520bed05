/** zod schemas of the study API's request bodies (strict: unknown fields are rejected). */
import { z } from 'zod';

export const GENDERS = ['female', 'male', 'other', 'undisclosed'] as const;

export const createSessionBody = z.strictObject({
  consent: z.literal(true, 'true (the participant must consent)'),
  age: z.int('an integer age in years').min(12).max(110).nullable().optional(),
  gender: z.enum(GENDERS).nullable().optional(),
  /** Set only by the dry-run simulator: its sessions are reported as simulated everywhere. */
  simulated: z.boolean().optional(),
});

const answerValue = z.union([
  z.string().regex(/^[A-Za-z0-9_-]{1,64}$/, 'a stimulus id'),
  z.int('an integer').min(1).max(5),
]);

export const responseBody = z.strictObject({
  trial: z.int('an integer trial index').min(0).max(999),
  /** The stimulus ids as shown (pairwise: [left, right]), checked against the assignment. */
  stimuli: z
    .array(z.string().regex(/^[A-Za-z0-9_-]{1,64}$/, 'a stimulus id'))
    .min(1)
    .max(2),
  answers: z.record(z.string().regex(/^[A-Za-z]{1,32}$/, 'a question id'), answerValue),
  /** How many times the participant started playback (the page requires a full watch first). */
  plays: z.int('an integer play count').min(1).max(10_000),
  /** Time from the trial's start to the answer, ms. */
  elapsedMs: z.int('an integer number of milliseconds').min(0).max(86_400_000),
});

export const finishBody = z.strictObject({}).optional();

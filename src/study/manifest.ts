/**
 * The study manifest (study/<name>/manifest.json): design, conditions, questions and the samples with
 * their stimulus files. Versioned, zod-validated; a malformed file is a FormatError naming the JSON path.
 * Stimulus ids are opaque (they say nothing about the condition) because the page sees them.
 */
import { z } from 'zod';
import { FormatError } from '../core/errors.ts';
import { LIKERT_LABELS, QUESTION_IDS } from './questions.ts';
import { MAX_TEXT_BYTES } from '../formats/limits.ts';
import { describeIssue, preview, typeName } from '../formats/zod-issue.ts';

export const MANIFEST_FORMAT = 'laughmotion-study';
export const MANIFEST_VERSION = 1;
export const DESIGNS = ['pairwise', 'likert'] as const;
export type Design = (typeof DESIGNS)[number];
export const CONDITION_IDS = ['tplhmm', 'ctplhmm', 'human'] as const;
export type ConditionId = (typeof CONDITION_IDS)[number];

/** A file inside the study folder's stimuli/ (no sub-folders, no "..": the server serves exactly these). */
const stimulusPath = z.string().regex(/^stimuli\/[A-Za-z0-9_-][A-Za-z0-9_.-]*$/, 'a path stimuli/<file>');
const ident = z.string().regex(/^[A-Za-z0-9_-]{1,64}$/, 'an id of letters, digits, _ or - (1-64)');

const stimulusSchema = z.strictObject({
  id: ident,
  condition: z.enum(CONDITION_IDS),
  motion: stimulusPath,
});

const sampleSchema = z.strictObject({
  id: ident,
  episode: z.strictObject({ subject: z.string().min(1), id: z.string().min(1) }),
  durationS: z.number().positive().max(600),
  phones: z.int().nonnegative(),
  audio: stimulusPath,
  face: stimulusPath,
  faceSeed: z.int().nonnegative(),
  stimuli: z.array(stimulusSchema).length(2),
});

const manifestSchema = z
  .strictObject({
    format: z.literal(MANIFEST_FORMAT),
    version: z.literal(MANIFEST_VERSION),
    name: ident,
    design: z.enum(DESIGNS),
    createdAt: z.iso.datetime(),
    seed: z.int().nonnegative().max(0xffffffff),
    simulatedCorpus: z.boolean(),
    dataNote: z.string(),
    source: z.strictObject({
      corpus: z.string(),
      testSubject: z.string(),
      bundle: z.string(),
      /** SHA-256 of the bundle file the stimuli were synthesized with (it may be retrained later). */
      bundleSha256: z.string().regex(/^[0-9a-f]{64}$/, '64 hex digits'),
      bundleTrainingSubjects: z.array(z.string()),
    }),
    /** [focus, reference]: pairwise reports the share preferring the focus; Likert compares the two. */
    conditions: z.array(z.strictObject({ id: z.enum(CONDITION_IDS), label: z.string().min(1) })).length(2),
    questions: z
      .array(z.strictObject({ id: z.enum(QUESTION_IDS), short: z.string().min(1), text: z.string().min(1) }))
      .min(1),
    likert: z.strictObject({ points: z.literal(5), labels: z.array(z.string().min(1)).length(5) }).nullable(),
    samples: z.array(sampleSchema).min(1).max(50),
  })
  .superRefine((m, ctx) => {
    const conds = m.conditions.map((c) => c.id);
    if (conds[0] === conds[1])
      ctx.addIssue({
        code: 'custom',
        path: ['conditions', 1, 'id'],
        message: 'a second, different condition',
      });
    if (m.design === 'likert' && m.likert === null)
      ctx.addIssue({ code: 'custom', path: ['likert'], message: 'Likert anchors for design "likert"' });
    const qs = new Set<string>();
    m.questions.forEach((q, i) => {
      if (qs.has(q.id))
        ctx.addIssue({
          code: 'custom',
          path: ['questions', i, 'id'],
          message: 'a question id not used before',
        });
      qs.add(q.id);
    });
    const ids = new Set<string>();
    m.samples.forEach((s, i) => {
      if (ids.has(s.id))
        ctx.addIssue({ code: 'custom', path: ['samples', i, 'id'], message: 'a sample id not used before' });
      ids.add(s.id);
      s.stimuli.forEach((st, j) => {
        if (ids.has(st.id))
          ctx.addIssue({
            code: 'custom',
            path: ['samples', i, 'stimuli', j, 'id'],
            message: 'a stimulus id not used before',
          });
        ids.add(st.id);
        if (st.condition !== conds[j])
          ctx.addIssue({
            code: 'custom',
            path: ['samples', i, 'stimuli', j, 'condition'],
            message: `condition "${conds[j]}" (stimuli in the order of "conditions")`,
          });
      });
    });
  });

export type StudyManifest = z.infer<typeof manifestSchema>;
export type StudySample = StudyManifest['samples'][number];

export function validateManifest(json: unknown, file = 'manifest.json'): StudyManifest {
  if (json === null || typeof json !== 'object' || Array.isArray(json))
    throw new FormatError(file, '(root)', 'a JSON object', typeName(json));
  const o = json as Record<string, unknown>;
  if (o.format !== MANIFEST_FORMAT)
    throw new FormatError(file, 'format', JSON.stringify(MANIFEST_FORMAT), preview(o.format));
  if (o.version !== MANIFEST_VERSION)
    throw new FormatError(
      file,
      'version',
      `${MANIFEST_VERSION} (the study manifest version this build reads)`,
      preview(o.version),
    );
  const r = manifestSchema.safeParse(json);
  if (!r.success) {
    const { where, expected, found } = describeIssue(r.error, json);
    throw new FormatError(file, where, expected, found);
  }
  return r.data;
}

export function parseManifest(text: string, file = 'manifest.json'): StudyManifest {
  if (text.length > MAX_TEXT_BYTES)
    throw new FormatError(file, 'JSON', `at most ${MAX_TEXT_BYTES} characters`, String(text.length));
  let json: unknown;
  try {
    json = JSON.parse(text);
  } catch (e) {
    throw new FormatError(file, 'JSON', 'valid JSON', (e as Error).message);
  }
  return validateManifest(json, file);
}

export const DEFAULT_LIKERT = { points: 5 as const, labels: [...LIKERT_LABELS] };

/** Stimulus id -> (sample, stimulus) lookup. */
export function stimulusIndex(
  m: StudyManifest,
): Map<string, { sample: StudySample; condition: ConditionId }> {
  const out = new Map<string, { sample: StudySample; condition: ConditionId }>();
  for (const s of m.samples)
    for (const st of s.stimuli) out.set(st.id, { sample: s, condition: st.condition });
  return out;
}

/**
 * The study manifest (study/<name>/manifest.json): design, conditions, questions and the samples with
 * their stimulus files (one per condition). What a design allows (its conditions, questions, scale)
 * comes from the design registry. Versioned, zod-validated; a malformed file is a FormatError naming the JSON path.
 * Stimulus ids are opaque (they say nothing about the condition) because the page sees them.
 */
import { z } from 'zod';
import { FormatError } from '../core/errors.ts';
import { MAX_CONDITIONS } from './api-schemas.ts';
import { designIds, findDesign, getDesign, type StudyDesign } from './designs/index.ts';
import { MAX_TEXT_BYTES } from '../formats/limits.ts';
import { describeIssue, preview, typeName } from '../formats/zod-issue.ts';

export { MAX_CONDITIONS };

export const MANIFEST_FORMAT = 'laughmotion-study';
export const MANIFEST_VERSION = 1;
/** A registered design id (designs/index.ts). */
export type Design = string;
export type ConditionId = string;

/** A file inside the study folder's stimuli/ (no sub-folders, no "..": the server serves exactly these). */
const stimulusPath = z.string().regex(/^stimuli\/[A-Za-z0-9_-][A-Za-z0-9_.-]*$/, 'a path stimuli/<file>');
const ident = z.string().regex(/^[A-Za-z0-9_-]{1,64}$/, 'an id of letters, digits, _ or - (1-64)');
const episodeRef = z.strictObject({ subject: z.string().min(1), id: z.string().min(1) });

const stimulusSchema = z.strictObject({
  id: ident,
  condition: ident,
  motion: stimulusPath,
  /** Its own sound (a source that makes sound too); absent: the sample's audio. */
  audio: stimulusPath.optional(),
  /** The episode the motion was made for, when it is not the sample's own (a mismatched pair). */
  from: episodeRef.optional(),
});

const sampleSchema = z.strictObject({
  id: ident,
  episode: episodeRef,
  durationS: z.number().positive().max(600),
  phones: z.int().nonnegative(),
  audio: stimulusPath,
  face: stimulusPath,
  faceSeed: z.int().nonnegative(),
  stimuli: z.array(stimulusSchema).min(1).max(MAX_CONDITIONS),
});

const manifestSchema = z
  .strictObject({
    format: z.literal(MANIFEST_FORMAT),
    version: z.literal(MANIFEST_VERSION),
    name: ident,
    design: ident,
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
    /** In the design's order ([focus, reference, ...]); each sample has one stimulus per condition, in this order. */
    conditions: z
      .array(z.strictObject({ id: ident, label: z.string().min(1) }))
      .min(1)
      .max(MAX_CONDITIONS),
    questions: z
      .array(
        z.strictObject({
          id: z.string().regex(/^[A-Za-z]{1,32}$/, 'a question id (letters)'),
          short: z.string().min(1),
          text: z.string().min(1),
        }),
      )
      .min(1),
    /** The rating scale of a design that rates (Likert, MOS); null for a choice design. */
    likert: z.strictObject({ points: z.int().min(2).max(11), labels: z.array(z.string().min(1)) }).nullable(),
    samples: z.array(sampleSchema).min(1).max(50),
  })
  .superRefine((m, ctx) => {
    const issue = (path: (string | number)[], message: string) =>
      ctx.addIssue({ code: 'custom', path, message });
    const design = findDesign(m.design);
    if (!design) return issue(['design'], `a registered study design (${designIds().join(', ')})`);
    if (design.scale && m.likert === null) issue(['likert'], `the rating scale of design "${m.design}"`);
    if (m.likert && m.likert.labels.length !== m.likert.points)
      issue(['likert', 'labels'], `${m.likert.points} labels (one per point)`);
    const offered = design.conditions.map((c) => c.id);
    const conds = m.conditions.map((c) => c.id);
    const min = design.minConditions ?? offered.length;
    if (conds.length < min || conds.length > offered.length)
      issue(
        ['conditions'],
        `${min === offered.length ? min : `${min}..${offered.length}`} conditions of design "${m.design}"`,
      );
    let at = -1;
    conds.forEach((c, i) => {
      const k = offered.indexOf(c);
      if (k < 0)
        issue(['conditions', i, 'id'], `a condition of design "${m.design}" (${offered.join(', ')})`);
      else if (k <= at)
        issue(
          ['conditions', i, 'id'],
          `conditions in the design's order without repeats (${offered.join(', ')})`,
        );
      at = Math.max(at, k);
    });
    const asked = new Set(design.questions.map((q) => q.id));
    const qs = new Set<string>();
    m.questions.forEach((q, i) => {
      if (!asked.has(q.id))
        issue(['questions', i, 'id'], `a question of design "${m.design}" (${[...asked].join(', ')})`);
      else if (qs.has(q.id)) issue(['questions', i, 'id'], 'a question id not used before');
      qs.add(q.id);
    });
    const ids = new Set<string>();
    m.samples.forEach((s, i) => {
      if (ids.has(s.id)) issue(['samples', i, 'id'], 'a sample id not used before');
      ids.add(s.id);
      if (s.stimuli.length !== conds.length)
        issue(['samples', i, 'stimuli'], `one stimulus per condition (${conds.length})`);
      s.stimuli.forEach((st, j) => {
        if (ids.has(st.id)) issue(['samples', i, 'stimuli', j, 'id'], 'a stimulus id not used before');
        ids.add(st.id);
        if (st.condition !== conds[j])
          issue(
            ['samples', i, 'stimuli', j, 'condition'],
            `condition "${conds[j]}" (stimuli in the order of "conditions")`,
          );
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

/** Stimulus id -> (sample, stimulus) lookup. */
export function stimulusIndex(
  m: StudyManifest,
): Map<string, { sample: StudySample; condition: ConditionId }> {
  const out = new Map<string, { sample: StudySample; condition: ConditionId }>();
  for (const s of m.samples)
    for (const st of s.stimuli) out.set(st.id, { sample: s, condition: st.condition });
  return out;
}

/** The registered design a (validated) manifest names. */
export const designOf = (m: StudyManifest): StudyDesign => getDesign(m.design);

/**
 * The laugh planner's model file (format `laughmotion-planner`, models/planner.json): an explicit-
 * duration (semi-Markov) chain over phone duration classes, each with its duration, intensity-label,
 * pitch and energy distributions at a few intensity levels. Everything in it is estimated by
 * train-planner.ts from a corpus's TextGrids and audio features; parsePlannerModel checks the shape and
 * the consistency of the dimensions and throws a FormatError naming the JSON path otherwise.
 */
import { z } from 'zod';
import { FormatError } from '../core/errors.ts';
import { PHONES, type Phone } from '../core/phonemes.ts';
import { describeIssue } from '../formats/zod-issue.ts';

export const PLANNER_FORMAT = 'laughmotion-planner';
export const PLANNER_VERSION = 1;
/** Points of the within-phone pitch and energy shapes, at (i + 0.5) / SHAPE_POINTS of the phone. */
export const SHAPE_POINTS = 5;

export interface PlannerState {
  label: Phone;
  /** Duration class of the label, 0 = shortest (duration-mixture.ts). */
  durationClass: number;
  /** Runs of this state separate bouts (silence longer than `pauseThresholdS`). */
  pause: boolean;
  /** Per intensity level: mean and sd of the natural log of the duration in seconds. */
  logDurMean: number[];
  logDurSd: number[];
  /** Per intensity level: probability that the phone is labelled high (0 for silence). */
  pHigh: number[];
  /** Share of the state's training frames that were voiced; the planner voices the phone's middle share. */
  voicedShare: number;
  /** Per level: mean pitch of its voiced frames, semitones from the speaker's median F0. */
  pitchSt: number[];
  /** Within-phone pitch shape (semitones from the phone's mean). */
  pitchShape: number[];
  /** Per level: mean energy, dB from the speaker's median non-silent energy. */
  energyDb: number[];
  /** Within-phone energy shape (dB from the phone's mean). */
  energyShape: number[];
}

/** Random effects of the contours: bout offset, phone offset, declination along a bout (end - start). */
export interface ContourEffects {
  boutSd: number;
  phoneSd: number;
  declination: number;
}

export interface PlannerModel {
  format: typeof PLANNER_FORMAT;
  version: typeof PLANNER_VERSION;
  /** Frame rate of the planned contours (the motion grid). */
  fps: number;
  /** Number of intensity levels; level k holds the training bouts ranked in [k / levels, (k + 1) / levels). */
  levels: number;
  /** Silence at least this long separates bouts (s): the boundary of the silence duration classes. */
  pauseThresholdS: number;
  states: PlannerState[];
  /** start[level][state]: the first phone after the initial silence. */
  start: number[][];
  /**
   * Buckets of a phone's position in its bout (the number of bout phones before it): bucket b holds
   * positions from edges[b - 1] (0 for b = 0) up to edges[b] - 1; a pause is in bucket 0.
   */
  boutPositionEdges: number[];
  /**
   * transitions[level][bucket][from][to]: the next phone (rows sum to 1; a row may be all 0 for an
   * unseen state).
   */
  transitions: number[][][][];
  /** Log-durations (s) of the silences that begin and end an episode (outside the chain). */
  initialSilence: { logMean: number; logSd: number };
  finalSilence: { logMean: number; logSd: number };
  pitch: ContourEffects & { refHz: number; unit: 'semitones' };
  energy: ContourEffects & { refDb: number; silenceFloorDb: number; unit: 'dB' };
  training: {
    source: string;
    subjects: string[];
    episodes: number;
    phones: number;
    /** Real transcribed laughs pooled into the phone chain (train-planner.ts), if any. */
    real?: { source: string; laughs: number; transitions: number; share: number };
  };
}

const num = z.number().finite();
const prob = num.min(0).max(1);
const stateSchema = z.strictObject({
  label: z.enum(PHONES),
  durationClass: z.number().int().min(0),
  pause: z.boolean(),
  logDurMean: z.array(num),
  logDurSd: z.array(num.positive()),
  pHigh: z.array(prob),
  voicedShare: prob,
  pitchSt: z.array(num),
  pitchShape: z.array(num).length(SHAPE_POINTS),
  energyDb: z.array(num),
  energyShape: z.array(num).length(SHAPE_POINTS),
});
const effects = { boutSd: num.min(0), phoneSd: num.min(0), declination: num };
const schema = z.strictObject({
  format: z.literal(PLANNER_FORMAT),
  version: z.literal(PLANNER_VERSION),
  fps: num.positive().max(1000),
  levels: z.number().int().min(1).max(16),
  pauseThresholdS: num.positive(),
  states: z.array(stateSchema).min(1).max(256),
  start: z.array(z.array(prob)),
  boutPositionEdges: z.array(z.number().int().min(1)).max(64),
  transitions: z.array(z.array(z.array(z.array(prob)))),
  initialSilence: z.strictObject({ logMean: num, logSd: num.positive() }),
  finalSilence: z.strictObject({ logMean: num, logSd: num.positive() }),
  pitch: z.strictObject({ ...effects, refHz: num.positive(), unit: z.literal('semitones') }),
  energy: z.strictObject({ ...effects, refDb: num, silenceFloorDb: num, unit: z.literal('dB') }),
  training: z.strictObject({
    source: z.string(),
    subjects: z.array(z.string()),
    episodes: z.number().int().min(0),
    phones: z.number().int().min(0),
    real: z
      .strictObject({
        source: z.string(),
        laughs: z.number().int().min(0),
        transitions: z.number().int().min(0),
        share: num.min(0).max(1),
      })
      .optional(),
  }),
});

/** Rows are stored rounded (serializePlannerModel); they are renormalised after the check. */
const ROW_TOLERANCE = 1e-4;

/** Checks a parsed value; throws FormatError(file, JSON path, expected) on the first problem. */
export function validatePlannerModel(value: unknown, file = 'planner.json'): PlannerModel {
  const r = schema.safeParse(value);
  if (!r.success) {
    const { where, expected, found } = describeIssue(r.error, value);
    throw new FormatError(file, where, expected, found);
  }
  const m = r.data as PlannerModel;
  const K = m.levels;
  const S = m.states.length;
  const fail = (where: string, expected: string, found: string): never => {
    throw new FormatError(file, where, expected, found);
  };
  m.states.forEach((s, i) => {
    for (const key of ['logDurMean', 'logDurSd', 'pHigh', 'pitchSt', 'energyDb'] as const)
      if (s[key].length !== K) fail(`states[${i}].${key}`, `${K} values (one per level)`, `${s[key].length}`);
  });
  if (m.start.length !== K) fail('start', `${K} rows (one per level)`, `${m.start.length}`);
  if (m.transitions.length !== K)
    fail('transitions', `${K} matrices (one per level)`, `${m.transitions.length}`);
  const checkRow = (row: number[], where: string, allowEmpty: boolean) => {
    if (row.length !== S) fail(where, `${S} probabilities (one per state)`, `${row.length}`);
    const sum = row.reduce((a, b) => a + b, 0);
    if (Math.abs(sum - 1) > ROW_TOLERANCE && !(allowEmpty && sum === 0))
      fail(
        where,
        allowEmpty ? 'probabilities summing to 1 (or all 0)' : 'probabilities summing to 1',
        String(sum),
      );
  };
  const B = m.boutPositionEdges.length + 1;
  m.boutPositionEdges.forEach((e, i) => {
    if (i > 0 && e <= m.boutPositionEdges[i - 1])
      fail(`boutPositionEdges[${i}]`, `an edge above ${m.boutPositionEdges[i - 1]}`, String(e));
  });
  for (let k = 0; k < K; k++) {
    checkRow(m.start[k], `start[${k}]`, false);
    if (m.transitions[k].length !== B)
      fail(`transitions[${k}]`, `${B} matrices (one per bout-position bucket)`, `${m.transitions[k].length}`);
    m.transitions[k].forEach((mat, b) => {
      if (mat.length !== S) fail(`transitions[${k}][${b}]`, `${S} rows`, `${mat.length}`);
      mat.forEach((row, i) => {
        checkRow(row, `transitions[${k}][${b}][${i}]`, true);
      });
    });
  }
  // Every state the chain can reach must be able to leave, or generation would stall.
  for (let k = 0; k < K; k++)
    for (let i = 0; i < S; i++) {
      const reachable = m.start[k][i] > 0 || m.transitions[k].some((mat) => mat.some((row) => row[i] > 0));
      for (let b = 0; b < B; b++)
        if (reachable && m.transitions[k][b][i].every((p) => p === 0))
          fail(`transitions[${k}][${b}][${i}]`, 'a row with a successor (the state is reachable)', 'all 0');
    }
  if (!m.states.some((s) => s.pause)) fail('states', 'at least one pause state', 'none');
  const normalise = (row: number[]) => {
    const sum = row.reduce((a, b) => a + b, 0);
    if (sum > 0) for (let j = 0; j < row.length; j++) row[j] /= sum;
  };
  for (let k = 0; k < K; k++) {
    normalise(m.start[k]);
    for (const mat of m.transitions[k]) for (const row of mat) normalise(row);
  }
  return m;
}

export function parsePlannerModel(text: string, file = 'planner.json'): PlannerModel {
  let json: unknown;
  try {
    json = JSON.parse(text);
  } catch (e) {
    throw new FormatError(file, 'JSON text', 'valid JSON', (e as Error).message);
  }
  return validatePlannerModel(json, file);
}

/** Rounded to 6 significant digits: the file stays small and the values are estimates anyway. */
export function serializePlannerModel(m: PlannerModel): string {
  return `${JSON.stringify(m, (_k, v) => (typeof v === 'number' && !Number.isInteger(v) ? Number(v.toPrecision(6)) : v))}\n`;
}

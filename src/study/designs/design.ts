/**
 * A study design, in the spirit of jsPsych's plugins: one object says everything a design is, so the
 * kit (prepare, server, page, simulator, analysis) iterates it and never asks which design it runs.
 * A design declares its conditions (where each stimulus comes from), how many stimuli a trial shows,
 * its questions and response scale, the zod schema of one answer, who sees what, a simulated
 * participant, the analysis, its text and its figure. The page finds the matching renderer by
 * `renderer` (src/app/study/designs/<renderer>.ts).
 */
import type { z } from 'zod';
import type { TopLevelSpec } from 'vega-lite';
import type { Rng } from '../../core/prng.ts';

/** Where a condition's stimulus comes from (stimulus-sources.ts makes it). */
export interface StimulusSourceSpec {
  /** A registered stimulus source: 'recorded', 'synthesized', ... */
  kind: string;
  /** The model kind, for sources that synthesize. */
  model?: string;
  /** Made for another episode's sound and cut to this sample's length (a mismatched pair). */
  mismatched?: boolean;
}

export interface ConditionSpec {
  id: string;
  label: string;
  source: StimulusSourceSpec;
}

export interface DesignQuestion {
  id: string;
  /** Short label for tables and figures. */
  short: string;
  /** The wording the participant reads. */
  text: string;
}

/** A points-point rating scale (1 = labels[0] ... points = labels[points - 1]). */
export interface RatingScale {
  points: number;
  labels: string[];
}

/** What a design needs of a study manifest (kept structural so the manifest module can import this one). */
export interface DesignManifest {
  name: string;
  seed: number;
  conditions: readonly { id: string; label: string }[];
  questions: readonly DesignQuestion[];
  likert: RatingScale | null;
  samples: readonly {
    id: string;
    durationS: number;
    stimuli: readonly { id: string; condition: string }[];
  }[];
}

/** One stored answer to one question: the stimulus it is about, its condition, and a number (or null for a choice). */
export interface StoredAnswer {
  stimulusId: string;
  condition: string;
  value: number | null;
}

/** One answer as the analysis reads it. Choice designs: `condition` = the chosen one, value null. */
export interface AnswerRow {
  participant: number;
  sampleId: string;
  question: string;
  condition: string;
  value: number | null;
}

/** A trial as shown: the sample and its stimuli (ids in the order shown, with their conditions). */
export interface ShownTrial {
  sampleId: string;
  stimuli: readonly { id: string; condition: string }[];
}

export type AnswerValue = string | number;

export interface StudyDesign<R = unknown> {
  id: string;
  /** One line for the CLI and the manifest's readers. */
  label: string;
  /** The consent page's description of what a trial is. */
  intro: string;
  /** What must be watched to the end before the questions open ("both animations", "the clip"). */
  watchTarget: string;
  /** The page renderer that draws the questions (src/app/study/designs/<renderer>.ts). */
  renderer: string;
  /** The conditions a study of this design prepares, in manifest order ([focus, reference, ...]). */
  conditions: readonly ConditionSpec[];
  /** A manifest may hold any ordered subset of `conditions` this large or larger (default: all of them). */
  minConditions?: number;
  /** How many stimuli one trial shows (side by side, one sound). */
  stimuliPerTrial: number;
  questions: readonly DesignQuestion[];
  /** The rating scale, or null for a design without one. */
  scale: RatingScale | null;
  /** Counterbalancing patterns (the server balances new participants over them). */
  patterns(m: DesignManifest): number;
  /** The stimulus ids a participant sees for one sample (in the order shown), given their pattern. */
  trialStimuli(m: DesignManifest, sampleIndex: number, pattern: number, rng: Rng): string[];
  /** The zod schema of one answer to a trial that showed `shown` (stimulus ids in order). */
  answerSchema(shown: readonly string[], m: DesignManifest): z.ZodType<AnswerValue>;
  /** An answer that passed answerSchema, as it is stored. */
  storeAnswer(value: AnswerValue, trial: ShownTrial): StoredAnswer;
  /** A seeded simulated participant: returns the answers to one trial (question id -> value). */
  simulator(m: DesignManifest, rng: Rng): (trial: ShownTrial) => Record<string, AnswerValue>;
  /** The analysis of the answers (JSON-serialisable). */
  analyze(m: DesignManifest, rows: readonly AnswerRow[]): R;
  /** The analysis as plain-text lines. */
  report(r: R, m: DesignManifest): string[];
  /** The figure (Vega-Lite, without title: figure.ts adds it). */
  figure(r: R, m: DesignManifest): Omit<TopLevelSpec, 'title' | '$schema'>;
}

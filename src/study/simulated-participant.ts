/**
 * A seeded simulated participant, for dry runs of the whole pipeline (never mixed up with people: the
 * sessions it creates are flagged `simulated`, and every figure with them says so). What it answers is
 * the design's simulator (designs/*.ts); this adds the play count and the demographics.
 */
import { Rng } from '../core/prng.ts';
import type { Assignment } from './assignment.ts';
import type { AnswerValue } from './designs/index.ts';
import { designOf, type StudyManifest } from './manifest.ts';

export interface SimulatedAnswers {
  /** Question id -> the design's answer value (a stimulus id, a rating, ...). */
  answers: Record<string, AnswerValue>;
  plays: number;
}

export function simulatedDemographics(rng: Rng): {
  age: number;
  gender: 'female' | 'male' | 'other' | 'undisclosed';
} {
  const g = rng.next();
  return {
    age: Math.max(18, Math.min(78, Math.round(rng.normal(36, 12)))),
    gender: g < 0.45 ? 'female' : g < 0.92 ? 'male' : g < 0.96 ? 'other' : 'undisclosed',
  };
}

export class SimulatedParticipant {
  private readonly rng: Rng;
  private readonly respond: ReturnType<ReturnType<typeof designOf>['simulator']>;

  constructor(
    private readonly m: StudyManifest,
    seed: number,
  ) {
    this.rng = new Rng(seed);
    this.respond = designOf(m).simulator(m, this.rng);
  }

  answer(a: Assignment, trialIndex: number): SimulatedAnswers {
    const t = a.trials[trialIndex];
    const sample = this.m.samples.find((s) => s.id === t.sampleId)!;
    const stimuli = t.stimuli.map((id) => ({
      id,
      condition: sample.stimuli.find((s) => s.id === id)!.condition,
    }));
    const answers = this.respond({ sampleId: t.sampleId, stimuli });
    return { answers, plays: 1 + (this.rng.next() < 0.3 ? 1 : 0) };
  }
}

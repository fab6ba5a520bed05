/**
 * A seeded simulated participant, for dry runs of the whole pipeline (never mixed up with people: the
 * sessions it creates are flagged `simulated`, and every figure with them says so). Pairwise: prefers
 * the focus condition with the paper's interval midpoints per question (71.5%, 66%, 64%, 68.5%),
 * shifted per participant on the logit scale. Likert: the focus condition about 0.7 point below the
 * reference (human) on average, with participant and answer noise, rounded to 1..5.
 */
import { Rng } from '../core/prng.ts';
import type { Assignment } from './assignment.ts';
import type { ConditionId, StudyManifest } from './manifest.ts';
import type { QuestionId } from './questions.ts';

const PAIRWISE_P: Record<QuestionId, number> = {
  naturalness: 0.715,
  synchronisation: 0.66,
  intensity: 0.64,
  interCorrelation: 0.685,
};
const LIKERT_MEAN: Record<'focus' | 'reference', Record<QuestionId, number>> = {
  focus: { naturalness: 3.0, synchronisation: 3.1, intensity: 2.9, interCorrelation: 3.0 },
  reference: { naturalness: 3.7, synchronisation: 3.6, intensity: 3.5, interCorrelation: 3.7 },
};

export interface SimulatedAnswers {
  /** Pairwise: chosen stimulus id; Likert: 1..5. */
  answers: Record<string, string | number>;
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
  private readonly bias: number;
  private readonly offset: number;

  constructor(
    private readonly m: StudyManifest,
    seed: number,
  ) {
    this.rng = new Rng(seed);
    this.bias = this.rng.normal(0, 0.4);
    this.offset = this.rng.normal(0, 0.45);
  }

  answer(a: Assignment, trialIndex: number): SimulatedAnswers {
    const t = a.trials[trialIndex];
    const sample = this.m.samples.find((s) => s.id === t.sampleId)!;
    const cond = (id: string): ConditionId => sample.stimuli.find((s) => s.id === id)!.condition;
    const focus = this.m.conditions[0].id;
    const answers: Record<string, string | number> = {};
    for (const q of this.m.questions) {
      if (this.m.design === 'pairwise') {
        const p0 = PAIRWISE_P[q.id];
        const p = 1 / (1 + Math.exp(-(Math.log(p0 / (1 - p0)) + this.bias)));
        const focusId = t.stimuli.find((id) => cond(id) === focus)!;
        const other = t.stimuli.find((id) => id !== focusId)!;
        answers[q.id] = this.rng.next() < p ? focusId : other;
      } else {
        const which = cond(t.stimuli[0]) === focus ? 'focus' : 'reference';
        const v = LIKERT_MEAN[which][q.id] + this.offset + this.rng.normal(0, 0.85);
        answers[q.id] = Math.max(1, Math.min(5, Math.round(v)));
      }
    }
    return { answers, plays: 1 + (this.rng.next() < 0.3 ? 1 : 0) };
  }
}

/**
 * Who sees what: every sample once, in a shuffled order; the design says which of the sample's
 * stimuli a trial shows and in what order (pairwise: both, left/right at random; Likert and MOS: one,
 * its condition counterbalanced over the design's patterns, which the server fills evenly). All draws
 * are seeded by (study seed, study name, participant number).
 */
import { Rng } from '../core/prng.ts';
import { designOf, type StudyManifest } from './manifest.ts';

export interface Trial {
  index: number;
  sampleId: string;
  /** Stimulus ids as shown (pairwise [left, right]; one clip: [it]). */
  stimuli: string[];
}

export interface Assignment {
  participant: number;
  /** Counterbalancing pattern (0..patterns-1). */
  pattern: number;
  trials: Trial[];
}

function shuffled<T>(items: readonly T[], rng: Rng): T[] {
  const a = [...items];
  for (let i = a.length - 1; i > 0; i--) {
    const j = rng.int(i + 1);
    [a[i], a[j]] = [a[j], a[i]];
  }
  return a;
}

function participantRng(m: StudyManifest, participant: number): Rng {
  return new Rng(`${m.seed}:${m.name}:participant:${participant}`);
}

/** Number of counterbalancing patterns of the study's design. */
export function patternCount(m: StudyManifest): number {
  return Math.max(1, designOf(m).patterns(m));
}

/** The pattern a new participant gets: fewest participants so far, ties to the lowest index. */
export function choosePattern(counts: readonly number[]): number {
  let best = 0;
  for (let g = 1; g < counts.length; g++) if (counts[g] < counts[best]) best = g;
  return best;
}

export function assign(m: StudyManifest, participant: number, pattern = 0): Assignment {
  const design = designOf(m);
  const rng = participantRng(m, participant);
  const order = shuffled(
    m.samples.map((s, i) => ({ s, i })),
    rng.fork('order'),
  );
  const sides = rng.fork('sides');
  const g = pattern % patternCount(m);
  const trials = order.map(
    ({ s, i }, index): Trial => ({ index, sampleId: s.id, stimuli: design.trialStimuli(m, i, g, sides) }),
  );
  return { participant, pattern: g, trials };
}

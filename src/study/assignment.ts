/**
 * Who sees what. Pairwise (study 1): every sample once, in a shuffled order, the two conditions
 * left/right at random per participant and trial. Likert (study 2): every sample once, each in one
 * condition; the condition is counterbalanced by a Latin square over the K conditions (pattern g shows
 * sample s in condition (s + g) mod K) and the server gives each new participant the pattern with the
 * fewest participants so far, so every clip is evaluated equally often (to within one participant per
 * pattern). All draws are seeded by (study seed, study name, participant number).
 */
import { Rng } from '../core/prng.ts';
import type { StudyManifest } from './manifest.ts';

export interface Trial {
  index: number;
  sampleId: string;
  /** Stimulus ids as shown: pairwise [left, right], Likert [the one clip]. */
  stimuli: string[];
}

export interface Assignment {
  participant: number;
  /** Likert counterbalancing pattern (0..K-1); pairwise: 0. */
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

export function participantRng(m: StudyManifest, participant: number): Rng {
  return new Rng(`${m.seed}:${m.name}:participant:${participant}`);
}

/** Number of counterbalancing patterns of the design. */
export function patternCount(m: StudyManifest): number {
  return m.design === 'likert' ? m.conditions.length : 1;
}

/** The pattern a new participant gets: fewest participants so far, ties to the lowest index. */
export function choosePattern(counts: readonly number[]): number {
  let best = 0;
  for (let g = 1; g < counts.length; g++) if (counts[g] < counts[best]) best = g;
  return best;
}

export function assign(m: StudyManifest, participant: number, pattern = 0): Assignment {
  const rng = participantRng(m, participant);
  const order = shuffled(
    m.samples.map((s, i) => ({ s, i })),
    rng.fork('order'),
  );
  const sides = rng.fork('sides');
  const K = m.conditions.length;
  const trials = order.map(({ s, i }, index): Trial => {
    if (m.design === 'pairwise') {
      const swap = sides.next() < 0.5;
      const ids = s.stimuli.map((st) => st.id);
      return { index, sampleId: s.id, stimuli: swap ? [ids[1], ids[0]] : ids };
    }
    return { index, sampleId: s.id, stimuli: [s.stimuli[(i + pattern) % K].id] };
  });
  return { participant, pattern: m.design === 'likert' ? pattern % K : 0, trials };
}

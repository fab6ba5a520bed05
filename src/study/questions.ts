/**
 * The four questions of the paper's perceptual studies (section 4.2), asked by the pairwise design
 * (study 1, "select the best animation") and the Likert design (study 2, one clip at a time). Other
 * designs declare their own questions (designs/*.ts).
 */
export const QUESTION_IDS = ['naturalness', 'synchronisation', 'intensity', 'interCorrelation'] as const;
export type PaperQuestionId = (typeof QUESTION_IDS)[number];
/** A question id of any design (letters only). */
export type QuestionId = string;

export interface Question {
  id: PaperQuestionId;
  /** Short label for tables and figures. */
  short: string;
  /** Pairwise wording ("which animation ..."). */
  pairwise: string;
  /** Likert wording (a statement to agree with). */
  likert: string;
}

export const QUESTIONS: readonly Question[] = [
  {
    id: 'naturalness',
    short: 'Naturalness',
    pairwise: 'Which animation looks more natural?',
    likert: 'The animation looks natural.',
  },
  {
    id: 'synchronisation',
    short: 'Synchronisation',
    pairwise: 'In which animation are the head and torso movements better synchronised with the laugh sound?',
    likert: 'The head and torso movements are synchronised with the laugh sound.',
  },
  {
    id: 'intensity',
    short: 'Intensity correlation',
    pairwise: 'In which animation do the torso movements better follow the intensity of the laughter?',
    likert: 'The torso movements follow the intensity of the laughter.',
  },
  {
    id: 'interCorrelation',
    short: 'Head-torso inter-correlation',
    pairwise: 'In which animation do the head and torso move together more convincingly?',
    likert: 'The head and torso move together convincingly.',
  },
];

/** 5-point Likert anchors (1 = strongly disagree ... 5 = strongly agree). */
export const LIKERT_LABELS = ['Strongly disagree', 'Disagree', 'Neutral', 'Agree', 'Strongly agree'] as const;

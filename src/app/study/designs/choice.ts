import { buildRadioQuestions, type QuestionRenderer, readRadios } from './renderer.ts';

/** Letters for the figures, left to right. */
const LETTERS = 'ABCDEFGH';
const SIDES = ['left', 'right'];

/** Pick one of the stimuli shown (pairwise): the answer is the chosen stimulus id. */
export const renderer: QuestionRenderer = {
  id: 'choice',
  figureLabels: (t) => t.stimuli.map((_, i) => LETTERS[i]),
  build(form, info, t, onChange) {
    form.classList.remove('likert-design');
    const options = t.stimuli.map((s, i) => ({
      value: s.id,
      label: t.stimuli.length === 2 ? `${LETTERS[i]} (${SIDES[i]})` : LETTERS[i],
    }));
    buildRadioQuestions(form, info, 'choices', options, onChange);
  },
  read: (form, info) => readRadios(form, info, (v) => v),
};

import { buildRadioQuestions, type QuestionRenderer, readRadios } from './renderer.ts';

/** Rate the one clip shown on the study's scale (Likert, MOS): the answer is the number 1..points. */
export const renderer: QuestionRenderer = {
  id: 'rating',
  figureLabels: () => [],
  build(form, info, _t, onChange) {
    form.classList.add('likert-design');
    const labels = info.likert?.labels ?? [];
    const options = labels.map((l, i) => ({ value: String(i + 1), label: l, num: String(i + 1) }));
    buildRadioQuestions(form, info, 'likert', options, onChange);
    form.style.setProperty('--points', String(labels.length || 5));
  },
  read: (form, info) => readRadios(form, info, Number),
};

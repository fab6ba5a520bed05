import type { ClientTrial, StudyInfo } from '../../../study/api-schemas.ts';
import type { AnswerValue } from '../../../study/designs/design.ts';

/**
 * How the page asks a design's questions (the design names its renderer; designs/index.ts finds it).
 * A renderer builds native form controls (radio groups: keyboard and screen readers work) and reads
 * the answers back as the values the design's answerSchema accepts.
 */
export interface QuestionRenderer {
  id: string;
  /** Builds the trial's questions into `form`; `onChange` runs whenever an answer changes. */
  build(form: HTMLFormElement, info: StudyInfo, trial: ClientTrial, onChange: () => void): void;
  /** The answers (question id -> value), or null while a question is unanswered. */
  read(form: HTMLFormElement, info: StudyInfo): Record<string, AnswerValue> | null;
  /** Badges drawn above the figures (one per stimulus shown), e.g. A and B; none for one clip. */
  figureLabels(trial: ClientTrial): string[];
}

export interface RadioOption {
  value: string;
  label: string;
  /** A big number above the label (rating scales). */
  num?: string;
}

/** One fieldset per question, with one radio group of `options`. */
export function buildRadioQuestions(
  form: HTMLFormElement,
  info: StudyInfo,
  groupClass: string,
  options: RadioOption[],
  onChange: () => void,
): void {
  form.replaceChildren();
  info.questions.forEach((q, qi) => {
    const fs = document.createElement('fieldset');
    fs.className = 'question';
    const lg = document.createElement('legend');
    lg.textContent = `${qi + 1}. ${q.text}`;
    fs.append(lg);
    const opts = document.createElement('div');
    opts.className = groupClass;
    for (const [oi, o] of options.entries()) {
      const id = `q-${q.id}-${oi}`;
      const wrap = document.createElement('label');
      wrap.className = 'option';
      wrap.htmlFor = id;
      const input = document.createElement('input');
      input.type = 'radio';
      input.name = q.id;
      input.value = o.value;
      input.id = id;
      input.addEventListener('change', onChange);
      const span = document.createElement('span');
      span.textContent = o.label;
      if (o.num) {
        const num = document.createElement('span');
        num.className = 'num';
        num.textContent = o.num;
        wrap.append(input, num, span);
      } else wrap.append(input, span);
      opts.append(wrap);
    }
    fs.append(opts);
    form.append(fs);
  });
}

/** The checked value of each question's group, or null while one is unanswered. */
export function readRadios(
  form: HTMLFormElement,
  info: StudyInfo,
  parse: (v: string) => AnswerValue,
): Record<string, AnswerValue> | null {
  const out: Record<string, AnswerValue> = {};
  for (const q of info.questions) {
    const c = form.querySelector<HTMLInputElement>(`input[name="${q.id}"]:checked`);
    if (!c) return null;
    out[q.id] = parse(c.value);
  }
  return out;
}

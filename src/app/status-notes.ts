import { describeLaughterCheck } from '../analysis/laughter-check.ts';
import { ui } from './page-dom.ts';
import { state } from './page-state.ts';

/** The page's status line and notes: what happened, errors over the stage, the busy indicator. */
export function say(text: string, error = false): void {
  ui.status.textContent = text;
  ui.status.classList.toggle('error', error);
  // An error stays over the stage until dismissed or superseded by the next result.
  ui.alertText.textContent = error ? text : '';
  ui.alert.hidden = !error;
  ui.alert.classList.remove('warn');
  if (error) console.warn(text);
}

/** The seed field's value as the integer actually used; a wrong entry is corrected in the field. */
export function seedValue(): number {
  const raw = ui.seed.value.trim();
  const n = Number(raw);
  const used = Number.isFinite(n) ? Math.min(4294967295, Math.max(0, Math.floor(n))) : 0;
  if (raw !== String(used)) {
    ui.seed.value = String(used);
    ui.seedNote.textContent = `The seed is a whole number ≥ 0: "${raw}" was read as ${used}.`;
    ui.seedNote.classList.add('warn');
  } else if (ui.seedNote.classList.contains('warn')) {
    ui.seedNote.textContent = '';
    ui.seedNote.classList.remove('warn');
  }
  return used;
}

/** The sample menu names what is loaded: a sample, or an entry for the visitor's own sound. */
export function showSourceInMenu(label: string, sampleId?: string): void {
  let own = ui.sample.querySelector<HTMLOptionElement>('option[data-own]');
  if (sampleId !== undefined) {
    own?.remove();
    ui.sample.value = sampleId;
    ui.loadSample.disabled = false;
    return;
  }
  if (!own) {
    own = document.createElement('option');
    own.dataset.own = '';
    own.value = '';
    ui.sample.prepend(own);
  }
  own.textContent = label;
  ui.sample.value = '';
  // Nothing to (re)load from the menu until a sample is picked.
  ui.loadSample.disabled = true;
}

/** The laughter check under the status; a sound that is not (mostly) laughter is also said over the stage. */
export function showLaughCheck(): void {
  const c = state.laughCheck;
  const text = c ? describeLaughterCheck(c) : '';
  const doubtful = !!c && c.verdict !== 'laughter';
  ui.laughCheck.textContent = text;
  ui.laughCheck.classList.toggle('warn', doubtful);
  if (doubtful && ui.alert.hidden) {
    ui.alertText.textContent = text;
    ui.alert.hidden = false;
    ui.alert.classList.add('warn');
  } else if (!doubtful && ui.alert.classList.contains('warn')) {
    // The warning was about the previous sound; an error (no 'warn') stays until superseded.
    ui.alert.hidden = true;
    ui.alert.classList.remove('warn');
  }
}

let busyCount = 0;
export async function busy<T>(label: string, job: () => Promise<T>): Promise<T> {
  busyCount++;
  ui.busy.hidden = false;
  ui.busyText.textContent = label;
  ui.progress.removeAttribute('value');
  try {
    return await job();
  } finally {
    if (--busyCount === 0) ui.busy.hidden = true;
  }
}
export const progress = (stage: string, fraction: number) => {
  ui.busyText.textContent = stage;
  ui.progress.value = fraction;
};

export const guard = (fn: () => Promise<void>) => () => {
  fn().catch((e) => say((e as Error).message, true));
};

/** The close button of the error over the stage. */
export function installAlert(): void {
  ui.alertClose.addEventListener('click', () => {
    ui.alert.hidden = true;
  });
}

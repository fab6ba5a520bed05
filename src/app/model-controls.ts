import { ui } from './page-dom.ts';
import { type Choice, client, live, state } from './page-state.ts';
import type { ModelChoice } from './pipeline-messages.ts';
import { busy, guard, seedValue } from './status-notes.ts';
import { analyse, makeTakes } from './takes.ts';

// The models: the menus of model kinds, the worker's status (what this build can synthesize and
// transcribe), a bundle the visitor trained, the seed and the Expressiveness slider.

/**
 * The model menus list the registered model kinds (models/kinds/): the most elaborate first, then
 * the recorded motion; the side-by-side menu starts with the recorded motion.
 */
export async function listModelKinds(): Promise<void> {
  const { modelKinds } = await import('../models/kinds/index.ts');
  const recordedOption = ui.model.options[0];
  for (const k of [...modelKinds()].reverse()) ui.model.add(new Option(k.description, k.id), recordedOption);
  ui.model.value = ui.model.options[0].value;
  for (const k of modelKinds()) ui.model2.add(new Option(k.label, k.id));
  ui.model2.value = 'recorded';
}

let statusPromise: Promise<void> | null = null;
/** Loads the models once (the worker's status), with the busy indicator. */
export function loadStatus(): Promise<void> {
  statusPromise ??= busy('loading the models', () => client().status()).then((s) => {
    if (!state.status) state.status = s;
    performance.mark('laugh:status');
    applyStatus();
  });
  return statusPromise;
}

/** What the build offers: options it cannot serve are disabled, with a note saying why. */
export function applyStatus(): void {
  const s = state.status;
  if (!s) return;
  const notes: string[] = [];
  const synthOk = s.synthesis.ok;
  const hasRecorded = !!state.source?.recorded;
  for (const sel of [ui.model, ui.model2]) {
    for (const opt of Array.from(sel.options)) {
      const v = opt.value as Choice;
      opt.disabled = v === 'recorded' ? !hasRecorded : !synthOk || !s.models.includes(v as ModelChoice);
    }
    if (sel.selectedOptions[0]?.disabled) {
      const ok = Array.from(sel.options).find((o) => !o.disabled);
      if (ok) sel.value = ok.value;
    }
  }
  if (!synthOk) notes.push(`Synthesis unavailable: ${s.synthesis.note}.`);
  else if (s.bundleInfo) notes.push(`Models: ${s.bundleInfo}.`);
  if (!hasRecorded) notes.push('Recorded motion exists only for the samples.');
  const autoOpt = ui.phonesSource.options[1];
  autoOpt.disabled = !s.transcription.ok;
  ui.phonesSource.options[0].disabled = !state.source?.givenPhones;
  if (!s.transcription.ok) notes.push(`Automatic phones unavailable: ${s.transcription.note}.`);
  if (state.source && !state.source.givenPhones && s.transcription.ok) ui.phonesSource.value = 'auto';
  if (state.source?.givenPhones && ui.phonesSource.value === 'auto' && !s.transcription.ok)
    ui.phonesSource.value = 'given';
  const anyModel = Array.from(ui.model.options).some((o) => !o.disabled);
  ui.newTake.disabled = !synthOk;
  ui.expressiveness.disabled = !synthOk;
  ui.compare.disabled = !anyModel;
  ui.model.disabled = !anyModel;
  ui.micLive.disabled = !live.supported();
  ui.modelNote.textContent = notes.join(' ');
  showExpressiveness();
}

/** The slider's gain, rounded to its step (0..2). */
export function expressiveness(): number {
  const v = Math.round(Number(ui.expressiveness.value) * 10) / 10;
  return Number.isFinite(v) ? Math.min(2, Math.max(0, v)) : 1;
}

/** The slider's value, and a note saying that recorded motion is not scaled. */
export function showExpressiveness(): void {
  ui.expressivenessValue.value = `${expressiveness().toFixed(1)}×`;
  const recorded = [ui.model.value, ...(ui.compare.checked ? [ui.model2.value] : [])].includes('recorded');
  ui.expressivenessNote.textContent = recorded
    ? 'Recorded motion is shown as recorded: the gain applies to the synthesized takes only.'
    : 'Gain on the synthesized head, torso, shoulder and arm motion around the rest pose (1 = as trained).';
}

/** The model menus, side by side, phones source, seed, New take, the slider and the bundle input. */
export function installModelControls(): void {
  ui.model.addEventListener('change', guard(makeTakes));
  ui.model2.addEventListener('change', guard(makeTakes));
  ui.compare.addEventListener('change', guard(makeTakes));
  for (const el of [ui.model, ui.model2, ui.compare]) el.addEventListener('change', showExpressiveness);
  ui.expressiveness.addEventListener('input', showExpressiveness);
  // Re-synthesize once the visitor lets go (a drag fires many 'input' events, one 'change').
  ui.expressiveness.addEventListener('change', guard(makeTakes));
  ui.phonesSource.addEventListener('change', guard(analyse));
  ui.seed.addEventListener('change', guard(makeTakes));
  ui.newTake.addEventListener(
    'click',
    guard(async () => {
      ui.seed.value = String((seedValue() + 1) % 4294967296);
      await makeTakes();
    }),
  );
  ui.bundle.addEventListener(
    'change',
    guard(async () => {
      const f = ui.bundle.files?.[0];
      if (!f) return;
      const next = await busy('loading models', async () => client().loadBundle(await f.text(), f.name));
      state.status = next;
      if (ui.model.value === 'recorded' && next.models.length > 0) ui.model.value = 'ctplhmm';
      applyStatus();
      await makeTakes();
    }),
  );
}

/**
 * The "Make it laugh" panel: duration, intensity, voice and seed, and a Laugh button that plans a laugh
 * (models/planner.json, src/planner), renders its sound with the laughter voice and hands sound,
 * planned phones and planned pitch/energy to the page, which synthesizes the motion with the chosen
 * model and plays both together, with the plots and exports of any other laugh. Planning and rendering
 * run here on the main thread (a few tens of ms for seconds of laughter: tests/bench/planner.bench.ts).
 */
import type { AudioData, AudioFeatures, PhoneSegment } from '../core/types.ts';
import { encodeWav } from '../formats/wav.ts';
import { LAUGH_VOICES, resolveLaughVoice } from '../planner/laugh-voices.ts';
import { planLaugh } from '../planner/plan-laugh.ts';
import { type PlannerModel, parsePlannerModel } from '../planner/planner-model.ts';
import { renderLaughAudio } from '../planner/render-laugh-audio.ts';
import { download } from './exports.ts';

/** The planner shipped with the build, if it was trained (a build without it says so). */
const plannerUrls = import.meta.glob<string>('../../models/planner.json', {
  query: '?url',
  import: 'default',
  eager: true,
});

export interface MadeLaugh {
  name: string;
  audio: AudioData;
  phones: PhoneSegment[];
  features: AudioFeatures;
  seed: number;
}

export interface MakeLaughHooks {
  /** Loads the laugh as the page's sound, synthesizes its motion and plays both. */
  play(laugh: MadeLaugh): Promise<void>;
  /** Shows an error to the visitor. */
  fail(message: string): void;
}

const DURATION_RANGE = [0.5, 30] as const;

function el<K extends keyof HTMLElementTagNameMap>(
  tag: K,
  attrs: Record<string, string> = {},
  ...children: (Node | string)[]
): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  e.append(...children);
  return e;
}

export interface MakeLaughPanel {
  /** The last laugh made (for tests and the WAV export). */
  readonly last: MadeLaugh | null;
  readonly planner: Promise<PlannerModel | null>;
}

export function mountMakeLaughPanel(root: HTMLElement, hooks: MakeLaughHooks): MakeLaughPanel {
  const duration = el('input', {
    id: 'ml-duration',
    type: 'number',
    min: String(DURATION_RANGE[0]),
    max: String(DURATION_RANGE[1]),
    step: '0.1',
    value: '2.5',
  });
  const intensity = el('input', {
    id: 'ml-intensity',
    type: 'range',
    min: '0',
    max: '1',
    step: '0.05',
    value: '0.7',
  });
  const intensityValue = el('output', { id: 'ml-intensity-value', for: 'ml-intensity' }, '0.70');
  const voice = el(
    'select',
    { id: 'ml-voice' },
    ...LAUGH_VOICES.map((v) => el('option', { value: v.id }, v.label)),
  );
  const seed = el('input', {
    id: 'ml-seed',
    type: 'number',
    min: '0',
    max: '4294967295',
    step: '1',
    value: '1',
  });
  const laughButton = el('button', { id: 'ml-laugh', type: 'button', disabled: '' }, 'Laugh');
  const wavButton = el('button', { id: 'ml-wav', type: 'button', disabled: '' }, 'WAV');
  const note = el(
    'p',
    { id: 'ml-note', class: 'note', 'aria-live': 'polite' },
    'Loading the laugh planner ...',
  );
  root.replaceChildren(
    el(
      'fieldset',
      { class: 'make-laugh' },
      el('legend', {}, 'Make it laugh'),
      el(
        'div',
        { class: 'row' },
        el('label', { class: 'inline', for: 'ml-duration' }, 'Duration (s)'),
        duration,
      ),
      el(
        'div',
        { class: 'row' },
        el('label', { class: 'inline', for: 'ml-intensity' }, 'Intensity'),
        intensity,
        intensityValue,
      ),
      el('label', { for: 'ml-voice' }, 'Voice'),
      voice,
      el(
        'div',
        { class: 'row' },
        el('label', { class: 'inline', for: 'ml-seed' }, 'Seed'),
        seed,
        laughButton,
        wavButton,
      ),
      note,
    ),
  );
  intensity.addEventListener('input', () => {
    intensityValue.value = Number(intensity.value).toFixed(2);
  });

  let last: MadeLaugh | null = null;
  const url = Object.values(plannerUrls)[0];
  const planner: Promise<PlannerModel | null> = url
    ? fetch(url)
        .then((r) => r.text())
        .then((t) => parsePlannerModel(t, 'models/planner.json'))
        .then((m) => {
          laughButton.disabled = false;
          note.textContent = `Planner trained on ${m.training.episodes} simulated laughs; intensity 0 and 1 are like their quietest and loudest bouts.`;
          return m;
        })
        .catch((e) => {
          note.textContent = `The laugh planner could not be loaded: ${(e as Error).message}`;
          note.classList.add('warn');
          return null;
        })
    : Promise.resolve(null).then(() => {
        note.textContent =
          'No laugh planner in this build (npm run train:planner writes models/planner.json).';
        note.classList.add('warn');
        return null;
      });

  /** A field's number, clamped into its range and written back so the field shows what is used. */
  const numberOf = (input: HTMLInputElement, lo: number, hi: number, fallback: number, integer = false) => {
    let v = Number(input.value);
    if (!Number.isFinite(v)) v = fallback;
    v = Math.min(hi, Math.max(lo, integer ? Math.floor(v) : v));
    input.value = String(v);
    return v;
  };

  laughButton.addEventListener('click', () => {
    void (async () => {
      const model = await planner;
      if (!model) return;
      laughButton.disabled = true;
      try {
        const d = numberOf(duration, DURATION_RANGE[0], DURATION_RANGE[1], 2.5);
        const u = numberOf(intensity, 0, 1, 0.7);
        const s = numberOf(seed, 0, 4294967295, 1, true);
        const v = resolveLaughVoice(voice.value);
        const t0 = performance.now();
        const plan = planLaugh(model, { duration: d, intensity: u, seed: s, pitchHz: v.pitch.medianHz });
        const { audio } = renderLaughAudio(plan, { voice: v, seed: s });
        const ms = performance.now() - t0;
        const phones = plan.phones.map(({ label, intensity: i, start, end }) => ({
          label,
          intensity: i,
          start,
          end,
        }));
        last = {
          name: `Planned laugh (${d} s, intensity ${u.toFixed(2)}, ${voice.value} voice)`,
          audio,
          phones,
          features: plan.features,
          seed: s,
        };
        const sounding = phones.filter((p) => p.label !== 'sil').length;
        note.textContent = `Planned ${phones.length} phones (${sounding} sounding) and rendered ${d} s of sound in ${ms.toFixed(0)} ms.`;
        note.classList.remove('warn');
        wavButton.disabled = false;
        await hooks.play(last);
      } catch (e) {
        hooks.fail(`Make it laugh: ${(e as Error).message}`);
      } finally {
        laughButton.disabled = false;
      }
    })();
  });
  wavButton.addEventListener('click', () => {
    if (!last) return;
    download(
      encodeWav(last.audio, { bitDepth: 16 }) as Uint8Array<ArrayBuffer>,
      `planned-laugh-seed${last.seed}.wav`,
      'audio/wav',
    );
  });
  return {
    get last() {
      return last;
    },
    planner,
  };
}

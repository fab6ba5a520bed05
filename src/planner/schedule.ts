/**
 * The agent interface: a schedule of laughs, JSON `[{ "at": 0.4, "duration": 2.5, "intensity": 0.8 }]`
 * (at and duration in seconds, intensity as in intensity-curve.ts), planned as one timeline: silence
 * before and between the laughs, each laugh planned with its own seed (forked from the schedule's).
 */
import { FormatError } from '../core/errors.ts';
import { Rng } from '../core/prng.ts';
import { MAX_DURATION_S } from '../formats/limits.ts';
import { type IntensityInput, validateIntensity } from './intensity-curve.ts';
import { type LaughPlan, MIN_PLAN_DURATION_S, type PlannedPhone, planLaugh } from './plan-laugh.ts';
import type { PlannerModel } from './planner-model.ts';

export interface ScheduledLaugh {
  /** Start (s) on the schedule's timeline. */
  at: number;
  duration: number;
  intensity: IntensityInput;
}

const MAX_ITEMS = 10_000;

/** Checks a parsed schedule (an array of { at, duration, intensity }); FormatError on the first problem. */
export function validateSchedule(value: unknown, file = 'schedule.json'): ScheduledLaugh[] {
  if (!Array.isArray(value) || value.length === 0)
    throw new FormatError(
      file,
      '(root)',
      'a non-empty array of { at, duration, intensity }',
      Array.isArray(value) ? 'an empty array' : typeof value,
    );
  if (value.length > MAX_ITEMS)
    throw new FormatError(file, '(root)', `at most ${MAX_ITEMS} laughs`, String(value.length));
  const items = value.map((raw: unknown, i): ScheduledLaugh => {
    if (raw === null || typeof raw !== 'object' || Array.isArray(raw))
      throw new FormatError(
        file,
        `[${i}]`,
        'an object { at, duration, intensity }',
        raw === null ? 'null' : typeof raw,
      );
    const o = raw as Record<string, unknown>;
    for (const key of Object.keys(o))
      if (!['at', 'duration', 'intensity'].includes(key))
        throw new FormatError(
          file,
          `[${i}].${key}`,
          'no such field (at, duration and intensity only)',
          'an unknown field',
        );
    const at = o.at ?? 0;
    if (typeof at !== 'number' || !Number.isFinite(at) || at < 0 || at > MAX_DURATION_S)
      throw new FormatError(
        file,
        `[${i}].at`,
        `a start time in seconds from 0 to ${MAX_DURATION_S}`,
        String(o.at),
      );
    const d = o.duration;
    if (typeof d !== 'number' || !Number.isFinite(d) || d < MIN_PLAN_DURATION_S || d > MAX_DURATION_S)
      throw new FormatError(
        file,
        `[${i}].duration`,
        `seconds from ${MIN_PLAN_DURATION_S} to ${MAX_DURATION_S}`,
        String(d),
      );
    return { at, duration: d, intensity: validateIntensity(o.intensity, file, `[${i}].intensity`) };
  });
  for (let i = 1; i < items.length; i++)
    if (items[i].at < items[i - 1].at + items[i - 1].duration - 1e-9)
      throw new FormatError(
        file,
        `[${i}].at`,
        `a start at or after the previous laugh's end (${items[i - 1].at + items[i - 1].duration} s), in time order`,
        String(items[i].at),
      );
  if (items[items.length - 1].at + items[items.length - 1].duration > MAX_DURATION_S)
    throw new FormatError(
      file,
      `[${items.length - 1}]`,
      `a schedule ending within ${MAX_DURATION_S} s`,
      'later',
    );
  return items;
}

export function parseSchedule(text: string, file = 'schedule.json'): ScheduledLaugh[] {
  let json: unknown;
  try {
    json = JSON.parse(text);
  } catch (e) {
    throw new FormatError(file, 'JSON text', 'valid JSON', (e as Error).message);
  }
  return validateSchedule(json, file);
}

export interface ScheduleOptions {
  seed?: number;
  pitchHz?: number;
}

/** One plan for the whole schedule: phones and contours on one timeline from 0 to the last laugh's end. */
export function planSchedule(
  model: PlannerModel,
  schedule: readonly ScheduledLaugh[],
  options: ScheduleOptions = {},
): LaughPlan {
  const seed = options.seed ?? 1;
  const rng = new Rng(seed);
  const fps = model.fps;
  const duration = schedule[schedule.length - 1].at + schedule[schedule.length - 1].duration;
  const n = Math.round(duration * fps);
  const pitchHz = new Float64Array(n);
  const energyDb = new Float64Array(n);
  const intensity = new Float64Array(n);
  // Between laughs: the level of the model's quietest pause.
  const pauses = model.states.filter((s) => s.pause);
  const restDb = model.energy.refDb + Math.min(...pauses.map((s) => s.energyDb[0]));
  energyDb.fill(restDb);
  const silState = model.states.indexOf(pauses[0]);
  const phones: PlannedPhone[] = [];
  let t = 0;
  let bouts = 0;
  const pushSilence = (end: number) => {
    if (end <= t + 1e-9) return;
    const last = phones[phones.length - 1];
    if (last && last.label === 'sil') last.end = end;
    else phones.push({ label: 'sil', intensity: null, start: t, end, state: silState, bout: -1 });
    t = end;
  };
  schedule.forEach((item, i) => {
    pushSilence(item.at);
    const plan = planLaugh(model, {
      duration: item.duration,
      intensity: item.intensity,
      seed: rng.fork(i).seed,
      ...(options.pitchHz === undefined ? {} : { pitchHz: options.pitchHz }),
    });
    for (const p of plan.phones) {
      const shifted = {
        ...p,
        start: p.start + item.at,
        end: p.end + item.at,
        bout: p.bout < 0 ? -1 : p.bout + bouts,
      };
      const last = phones[phones.length - 1];
      if (last && last.label === 'sil' && shifted.label === 'sil') last.end = shifted.end;
      else phones.push(shifted);
    }
    bouts += plan.phones.reduce((a, p) => Math.max(a, p.bout + 1), 0);
    t = item.at + item.duration;
    const off = Math.round(item.at * fps);
    for (let k = 0; k < plan.features.pitchHz.length && off + k < n; k++) {
      pitchHz[off + k] = plan.features.pitchHz[k];
      energyDb[off + k] = plan.features.energyDb[k];
      intensity[off + k] = plan.intensity[k];
    }
  });
  return { duration, phones, features: { fps, pitchHz, energyDb }, intensity, seed };
}

/**
 * Laugh on command: from (duration, intensity) or a schedule to a laugh's sound, phones and motion,
 * all from one plan. The planner (src/planner) draws the phones and the pitch and energy contours,
 * the laughter voice renders them, and the chosen motion model synthesizes head and torso from the
 * same phones and contours, exactly as it would from a recording's analysis.
 */
import type { AudioData } from './core/types.ts';
import { synthesizeFace } from './face/synthesize-face.ts';
import type { Laugh } from './laugh.ts';
import type { Bundle, ModelType } from './models/bundle.ts';
import type { IntensityInput } from './planner/intensity-curve.ts';
import { resolveLaughVoice } from './planner/laugh-voices.ts';
import { type LaughPlan, planLaugh } from './planner/plan-laugh.ts';
import type { PlannerModel } from './planner/planner-model.ts';
import { renderLaughAudio } from './planner/render-laugh-audio.ts';
import { planSchedule, type ScheduledLaugh } from './planner/schedule.ts';
import { synthesize } from './synthesis/synthesize.ts';
import type { Voice } from './voice/index.ts';

export interface PlannedLaughOptions {
  /** The trained planner (models/planner.json, parsePlannerModel). */
  planner: PlannerModel;
  /** Seconds, with `intensity`; or give `schedule` instead. */
  duration?: number;
  intensity?: IntensityInput;
  /** Several laughs on one timeline (src/planner/schedule.ts). */
  schedule?: readonly ScheduledLaugh[];
  /** Default 1: plan, voice and motion are all drawn from it. */
  seed?: number;
  /** Motion model, default 'ctplhmm'. */
  model?: ModelType;
  /** A registry id (src/planner/laugh-voices.ts) or a Voice; the plan's pitch follows its median. */
  voice?: string | Voice;
  /** Audio rate (Hz), default the voice's (44.1 kHz). */
  sampleRate?: number;
  /** Motion gain around the rest pose (SynthesisOptions.expressiveness). */
  expressiveness?: number;
}

export interface PlannedLaugh extends Laugh {
  audio: AudioData;
  plan: LaughPlan;
}

export function laugh(bundle: Bundle, options: PlannedLaughOptions): PlannedLaugh {
  const seed = options.seed ?? 1;
  const model = options.model ?? 'ctplhmm';
  const voice = resolveLaughVoice(options.voice);
  const pitchHz = voice.pitch.medianHz;
  let plan: LaughPlan;
  if (options.schedule) plan = planSchedule(options.planner, options.schedule, { seed, pitchHz });
  else {
    if (options.duration === undefined || options.intensity === undefined)
      throw new RangeError('laugh: give duration and intensity, or a schedule');
    plan = planLaugh(options.planner, {
      duration: options.duration,
      intensity: options.intensity,
      seed,
      pitchHz,
    });
  }
  const { audio } = renderLaughAudio(plan, {
    voice,
    seed,
    ...(options.sampleRate === undefined ? {} : { sampleRate: options.sampleRate }),
  });
  const phones = plan.phones.map(({ label, intensity, start, end }) => ({ label, intensity, start, end }));
  const motion = synthesize(
    bundle,
    { phones, features: plan.features },
    {
      model,
      seed,
      ...(options.expressiveness === undefined ? {} : { expressiveness: options.expressiveness }),
    },
  );
  const face = synthesizeFace(phones, {
    seed,
    duration: plan.duration,
    energyDb: plan.features.energyDb,
    energyFps: plan.features.fps,
  });
  return {
    motion,
    face,
    phones,
    phonesSource: 'planned',
    features: plan.features,
    duration: plan.duration,
    model,
    seed,
    audio,
    plan,
  };
}

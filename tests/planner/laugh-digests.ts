/**
 * Bit digests of a planned laugh's parts (the same code in Node and in the page: browser-page/main.ts),
 * and per-run timings of laugh() for the in-page bench.
 */
import type { Bundle, ModelType } from '../../src/models/bundle.ts';
import { laugh } from '../../src/planned-laugh.ts';
import { resolveLaughVoice } from '../../src/planner/laugh-voices.ts';
import { planLaugh } from '../../src/planner/plan-laugh.ts';
import type { PlannerModel } from '../../src/planner/planner-model.ts';
import { renderLaughAudio } from '../../src/planner/render-laugh-audio.ts';
import { synthesize } from '../../src/synthesis/synthesize.ts';
import { bitsDigest } from '../synthesis/bits-digest.ts';

export interface LaughConfig {
  duration: number;
  intensity: number;
  seed: number;
  model?: ModelType;
  voice?: string;
}

export interface LaughDigests {
  phones: string;
  pitch: string;
  energy: string;
  audio: string;
  motion: string;
  face: string;
}

const f64 = (a: ArrayLike<number>) => Float64Array.from(a);

export function laughDigests(bundle: Bundle, planner: PlannerModel, c: LaughConfig): LaughDigests {
  const out = laugh(bundle, { planner, ...c });
  const times = f64(out.phones.flatMap((p) => [p.start, p.end]));
  const labels = out.phones.map((p) => `${p.label}:${p.intensity}`).join(' ');
  return {
    phones: `${labels} ${bitsDigest([times])}`,
    pitch: bitsDigest([out.features.pitchHz]),
    energy: bitsDigest([out.features.energyDb]),
    audio: bitsDigest(out.audio.channels.map(f64)),
    motion: bitsDigest(out.motion.streams),
    face: bitsDigest(out.face.values.map(f64)),
  };
}

export interface TimingOptions {
  duration: number;
  intensity: number;
  runs: number;
  warmup: number;
  firstSeed: number;
  /** Also time the parts (plan, render, synthesis) apart on each seed, after laugh(). */
  parts: boolean;
}

export interface LaughTiming {
  /** laugh() end to end (wall ms). */
  total: number;
  /** Its parts, timed apart on the same seed (wall ms; NaN without `parts`). */
  plan: number;
  render: number;
  synth: number;
}

/** Wall milliseconds (performance.now) of laugh() (and of its parts) for runs seeds after warm-up. */
export function timeLaughs(bundle: Bundle, planner: PlannerModel, o: TimingOptions): LaughTiming[] {
  const out: LaughTiming[] = [];
  const pitchHz = resolveLaughVoice('default').pitch.medianHz;
  for (let i = -o.warmup; i < o.runs; i++) {
    const seed = o.firstSeed + i;
    const t0 = performance.now();
    laugh(bundle, { planner, duration: o.duration, intensity: o.intensity, seed });
    const t1 = performance.now();
    const timing = { total: t1 - t0, plan: Number.NaN, render: Number.NaN, synth: Number.NaN };
    if (o.parts) {
      const plan = planLaugh(planner, { duration: o.duration, intensity: o.intensity, seed, pitchHz });
      const t2 = performance.now();
      renderLaughAudio(plan, { seed });
      const t3 = performance.now();
      synthesize(bundle, { phones: plan.phones, features: plan.features }, { model: 'ctplhmm', seed });
      const t4 = performance.now();
      Object.assign(timing, { plan: t2 - t1, render: t3 - t2, synth: t4 - t3 });
    }
    if (i >= 0) out.push(timing);
  }
  return out;
}

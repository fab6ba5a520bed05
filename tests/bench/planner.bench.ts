/**
 * Laugh on command, for a 5 s laugh at intensity 0.7: planning (models/planner.json), rendering its
 * 44.1 kHz sound (the laughter voice, with the energy calibration of render-laugh-audio.ts) and CTPLHMM
 * motion synthesis from the plan (models/default.json), single thread, what the page does on "Laugh".
 * The figure is the median CPU time over seeds after warm-up (the machine may be shared); the parts
 * and the wall-clock median are in the note. Aim: <= 50 ms for the whole.
 */
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { parseBundle } from '../../src/models/bundle.ts';
import { planLaugh } from '../../src/planner/plan-laugh.ts';
import { parsePlannerModel } from '../../src/planner/planner-model.ts';
import { renderLaughAudio } from '../../src/planner/render-laugh-audio.ts';
import { synthesize } from '../../src/synthesis/synthesize.ts';
import type { Bench } from './bench-api.ts';
import { REPO } from './python-env.ts';
import { median } from '../../src/core/median.ts';

const cpuMs = (c0: NodeJS.CpuUsage) => {
  const c = process.cpuUsage(c0);
  return (c.user + c.system) / 1000;
};

const bench: Bench = async ({ quick }) => {
  const bundlePath = join(REPO, 'models/default.json');
  const plannerPath = join(REPO, 'models/planner.json');
  if (!existsSync(bundlePath) || !existsSync(plannerPath))
    throw new Error(
      'models/default.json or models/planner.json is missing (npm run train, npm run train:planner)',
    );
  const bundle = parseBundle(readFileSync(bundlePath, 'utf8'), bundlePath);
  const planner = parsePlannerModel(readFileSync(plannerPath, 'utf8'), plannerPath);
  const runs = quick ? 10 : 40;
  const parts = {
    plan: [] as number[],
    render: [] as number[],
    synth: [] as number[],
    total: [] as number[],
  };
  const wall: number[] = [];
  for (let i = -5; i < runs; i++) {
    const seed = 100 + i;
    const t0 = performance.now();
    let c = process.cpuUsage();
    const plan = planLaugh(planner, { duration: 5, intensity: 0.7, seed });
    const plan_ = cpuMs(c);
    c = process.cpuUsage();
    renderLaughAudio(plan, { sampleRate: 44100 });
    const render = cpuMs(c);
    c = process.cpuUsage();
    synthesize(
      bundle,
      { phones: plan.phones, features: plan.features },
      { model: 'ctplhmm', seed, output: 'smooth' },
    );
    const synth = cpuMs(c);
    if (i < 0) continue;
    wall.push(performance.now() - t0);
    parts.plan.push(plan_);
    parts.render.push(render);
    parts.synth.push(synth);
    parts.total.push(plan_ + render + synth);
  }
  const ms = median(parts.total);
  return [
    {
      id: 'planner.laugh5s.ms',
      label: `plan + render 44.1 kHz + CTPLHMM synthesis of a 5 s laugh (CPU ms, median of ${runs} seeds)`,
      value: ms,
      unit: 'ms',
      better: 'lower',
      note:
        `plan ${median(parts.plan).toFixed(2)} ms, render ${median(parts.render).toFixed(1)} ms, ` +
        `synthesis ${median(parts.synth).toFixed(2)} ms; wall median ${median(wall).toFixed(1)} ms (aim <= 50 ms)`,
    },
  ];
};
export default bench;

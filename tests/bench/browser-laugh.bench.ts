/**
 * Laugh on command in the page: laugh() (plan, 44.1 kHz sound with its energy calibration, CTPLHMM
 * motion and face) for a 5 s laugh at intensity 0.7, in headless Chromium's main thread on the shipped
 * models (models/default.json, models/planner.json), as the library runs in a page. The figure is the
 * page main thread's CPU time per laugh (DevTools' ThreadTime over the timed runs, after warm-up), which
 * other jobs on a shared machine do not inflate; the median wall time (performance.now), the parts
 * (timed apart on the same seeds) and the same loop in Node (CPU) are in the note and the baseline.
 * Aim: <= 50 ms.
 */
import { existsSync, readFileSync } from 'node:fs';
import os from 'node:os';
import { join } from 'node:path';
import { parseBundle } from '../../src/models/bundle.ts';
import { parsePlannerModel } from '../../src/planner/planner-model.ts';
import { devServerFor, launch, REPO } from '../e2e/harness.ts';
import { type LaughTiming, type TimingOptions, timeLaughs } from '../planner/laugh-digests.ts';
import type { Bench } from './bench-api.ts';
import { median } from '../../src/core/median.ts';

const part = (t: LaughTiming[], k: keyof LaughTiming) => median(t.map((x) => x[k]));

type PageApi = { plannedLaugh: { time: (b: string, p: string, o: TimingOptions) => Promise<LaughTiming[]> } };

const bench: Bench = async ({ quick }) => {
  const bundlePath = join(REPO, 'models/default.json');
  const plannerPath = join(REPO, 'models/planner.json');
  if (!existsSync(bundlePath) || !existsSync(plannerPath))
    throw new Error(
      'models/default.json or models/planner.json is missing (npm run train, npm run train:planner)',
    );
  const runs = quick ? 10 : 40;
  const options: TimingOptions = {
    duration: 5,
    intensity: 0.7,
    runs,
    warmup: 5,
    firstSeed: 100,
    parts: false,
  };
  const load0 = os.loadavg()[0];
  const { server, base } = await devServerFor(join(REPO, 'tests/planner/browser-page'));
  const browser = await launch();
  let pageCpu: number;
  let pageWall: LaughTiming[];
  let pageParts: LaughTiming[];
  try {
    const p = await browser.newPage();
    await p.goto(`${base}/index.html`);
    await p.waitForFunction(() => document.title === 'ready', null, { timeout: 60_000 });
    const cdp = await p.context().newCDPSession(p);
    await cdp.send('Performance.enable', { timeDomain: 'threadTicks' } as never);
    const time = (o: TimingOptions) =>
      p.evaluate(([b, pl, oo]) => (window as unknown as PageApi).plannedLaugh.time(b, pl, oo), [
        `/@fs${bundlePath}`,
        `/@fs${plannerPath}`,
        o,
      ] as const);
    const threadTime = async () =>
      ((await cdp.send('Performance.getMetrics')).metrics.find((m) => m.name === 'ThreadTime')?.value ?? 0) *
      1000;
    // Warm-up (and the models' parsing) outside the CPU window.
    await time({ ...options, runs: 1 });
    const c0 = await threadTime();
    pageWall = await time({ ...options, warmup: 0 });
    pageCpu = ((await threadTime()) - c0) / runs;
    pageParts = await time({ ...options, runs: quick ? 5 : 20, parts: true });
  } finally {
    await browser.close();
    await server.close();
  }
  const bundle = parseBundle(readFileSync(bundlePath, 'utf8'), bundlePath);
  const planner = parsePlannerModel(readFileSync(plannerPath, 'utf8'), plannerPath);
  timeLaughs(bundle, planner, { ...options, runs: 1 });
  const c0 = process.cpuUsage();
  const nodeWall = timeLaughs(bundle, planner, { ...options, warmup: 0 });
  const c = process.cpuUsage(c0);
  const nodeCpu = (c.user + c.system) / 1000 / runs;
  const load1 = os.loadavg()[0];
  return [
    {
      id: 'browser.laugh5s.cpu-ms',
      label: `laugh() of a 5 s laugh in the page (plan + 44.1 kHz sound + CTPLHMM motion and face; headless Chromium main thread, CPU ms per laugh over ${runs} seeds)`,
      value: pageCpu,
      unit: 'ms',
      better: 'lower',
      baseline: { label: 'the same in Node, this run (process CPU, all threads)', value: nodeCpu },
      note:
        `aim <= 50 ms; wall median in the page ${part(pageWall, 'total').toFixed(1)} ms (Node ${part(nodeWall, 'total').toFixed(1)} ms); ` +
        `parts in the page (wall medians): plan ${part(pageParts, 'plan').toFixed(2)} ms, render ${part(pageParts, 'render').toFixed(1)} ms, ` +
        `synthesis ${part(pageParts, 'synth').toFixed(2)} ms; one laugh at a time; machine load average ${load0.toFixed(1)} -> ${load1.toFixed(1)}`,
    },
  ];
};
export default bench;

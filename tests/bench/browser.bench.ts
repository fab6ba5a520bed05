/**
 * The demo page in headless Chromium (software GL: SwiftShader), on the production build:
 * time from navigation to the first animated frame, main-thread long tasks while a new take is
 * synthesized, frame time at 1280x720 while playing, the initial JavaScript size gzipped, and live
 * mode's lag behind the (fake) microphone.
 */
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import zlib from 'node:zlib';
import { serializeBundle } from '../../src/models/bundle.ts';
import { buildAndServe, launch, openDemo, REPO } from '../e2e/harness.ts';
import { smallBundle } from '../models/bundle-fixture.ts';
import type { Bench, BenchFigure } from './bench-api.ts';
import { procCpuMs, procStatFields } from './proc-stat.ts';

/** Scripts the HTML loads before any user action: the entry module and its modulepreloads. */
function initialJs(outDir: string): { bytes: number; gzip: number; files: string[] } {
  const html = fs.readFileSync(path.join(outDir, 'index.html'), 'utf8');
  const refs = new Set<string>();
  for (const m of html.matchAll(/<script[^>]+src="([^"]+\.js)"/g)) refs.add(m[1]);
  for (const m of html.matchAll(/<link[^>]+rel="modulepreload"[^>]+href="([^"]+\.js)"/g)) refs.add(m[1]);
  let bytes = 0;
  let gzip = 0;
  for (const r of refs) {
    const buf = fs.readFileSync(path.join(outDir, r.replace(/^\.?\//, '')));
    bytes += buf.length;
    gzip += zlib.gzipSync(buf, { level: 9 }).length;
  }
  return { bytes, gzip, files: [...refs] };
}

/** CPU milliseconds used so far by the Chromium processes this bench started (Linux /proc), or null elsewhere. */
function chromiumCpuMs(): number | null {
  if (!fs.existsSync('/proc/self/stat')) return null;
  const children = new Map<number, string[]>();
  for (const e of fs.readdirSync('/proc')) {
    if (!/^\d+$/.test(e)) continue;
    try {
      const parent = Number(procStatFields(e)[1]);
      children.set(parent, [...(children.get(parent) ?? []), e]);
    } catch {
      // gone meanwhile
    }
  }
  let cpuMs = 0;
  const todo = [String(process.pid)];
  while (todo.length) {
    for (const c of children.get(Number(todo.pop())) ?? []) {
      todo.push(c);
      try {
        if (!fs.readFileSync(`/proc/${c}/cmdline`, 'utf8').includes('chromium')) continue;
        cpuMs += procCpuMs(procStatFields(c));
      } catch {
        // gone meanwhile
      }
    }
  }
  return cpuMs;
}

/**
 * A visitor types the address into a browser that is already running: the fresh browser's own start-up
 * (headless Chromium builds its omnibox WebUI in a renderer of its own, about a second of CPU on one of
 * the two cores) is over before the page is asked for. Waits on about:blank until this bench's Chromium
 * processes use at most 10% of a core over 250 ms (6 s at most; 1.5 s without /proc). Returns the wait.
 */
async function untilBrowserIdle(page: import('playwright-core').Page): Promise<number> {
  await page.goto('about:blank');
  const t0 = Date.now();
  const first = chromiumCpuMs();
  if (first === null) {
    await page.waitForTimeout(1500);
    return Date.now() - t0;
  }
  let last: number = first;
  while (Date.now() - t0 < 6000) {
    await page.waitForTimeout(250);
    const now: number = chromiumCpuMs() ?? last;
    const used = now - last;
    last = now;
    if (used <= 25) break;
  }
  return Date.now() - t0;
}

const bench: Bench = async ({ quick }) => {
  const served = await buildAndServe();
  const idx = JSON.parse(fs.readFileSync(path.join(REPO, 'public/static/samples/index.json'), 'utf8'));
  const browser = await launch([
    '--use-fake-device-for-media-stream',
    '--use-fake-ui-for-media-stream',
    `--use-file-for-fake-audio-capture=${path.join(REPO, 'public/static', idx.samples[0].wav)}`,
  ]);
  const figures: BenchFigure[] = [];
  try {
    const js = initialJs(served.outDir);
    figures.push({
      id: 'browser.initial-js.gzip-kB',
      label: 'Demo initial JavaScript, gzipped',
      value: js.gzip / 1024,
      unit: 'kB',
      better: 'lower',
      note: `${js.files.length} file(s), ${(js.bytes / 1024).toFixed(0)} kB raw; aim < 300 kB; onnxruntime-web, GLTF and VRM code load on demand`,
    });

    const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
    await context.addInitScript(() => {
      const w = globalThis as unknown as { __longTasks: { start: number; duration: number }[] };
      w.__longTasks = [];
      new PerformanceObserver((list) => {
        for (const e of list.getEntries()) w.__longTasks.push({ start: e.startTime, duration: e.duration });
      }).observe({ type: 'longtask', buffered: true });
    });
    // Load -> first animated frame over cold loads: a fresh browser each (no program or HTTP cache,
    // no audio service running yet, a new renderer process), as a new visitor meets the page, asked
    // for once the browser itself has started (untilBrowserIdle).
    type Marks = {
      frame: number;
      presented: number;
      render: number;
      dcl: number;
      sample: number;
      offset: number;
      clock: number;
    };
    const readMarks = (p: import('playwright-core').Page) =>
      p.evaluate(`(() => {
      const at = (n) => performance.getEntriesByName(n)[0]?.startTime ?? NaN;
      const first = performance.getEntriesByName('laugh:first-render')[0];
      const frame = performance.getEntriesByName('laugh:first-animated-frame')[0];
      const nav = performance.getEntriesByType('navigation')[0];
      return { frame: frame ? frame.startTime : NaN, presented: at('laugh:first-frame-presented'),
        render: first ? first.duration : NaN, dcl: nav ? nav.domContentLoadedEventEnd : NaN,
        sample: at('laugh:sample-parsed'), offset: frame?.detail?.poseOffsetDeg ?? NaN, clock: frame?.detail?.time ?? NaN };
    })()`) as Promise<Marks>;
    const loads: (Marks & { load: number; settled: number })[] = [];
    for (let i = 0; i < (quick ? 1 : 5); i++) {
      const cold = await launch();
      try {
        const c = await cold.newContext({ viewport: { width: 1280, height: 720 } });
        const p = await c.newPage();
        const settled = await untilBrowserIdle(p);
        const load = os.loadavg()[0];
        await p.goto(served.url);
        // Nothing is evaluated in the page while it starts (Playwright's first evaluation injects its
        // helper script, ~20-30 ms on the page's main thread): the marks are read once it has settled.
        await p.waitForTimeout(2500);
        await p.waitForFunction(
          () => performance.getEntriesByName('laugh:first-frame-presented').length > 0,
          null,
          { timeout: 60_000 },
        );
        loads.push({ ...(await readMarks(p)), load, settled });
      } finally {
        await cold.close();
      }
    }
    const { page } = await openDemo(context, served.url);
    const marks = (await page.evaluate(`(() => {
      const at = (n) => performance.getEntriesByName(n)[0]?.startTime ?? NaN;
      return { status: at('laugh:status'), take: at('laugh:model-take') };
    })()`)) as { status: number; take: number };
    const load = os.loadavg()[0];
    const med = (f: (m: (typeof loads)[number]) => number) => {
      const v = loads.map(f).sort((a, b) => a - b);
      return v[v.length >> 1];
    };
    figures.push({
      id: 'browser.first-animated-frame.ms',
      label: `Page load to the first animated frame on screen (the muted greeting: a sample's recorded motion, the figure playing and turned away from its rest pose; median of ${loads.length} cold loads, a fresh browser each, the page asked for once the browser's own start-up is over)`,
      value: med((m) => m.presented),
      unit: 'ms',
      better: 'lower',
      note: `aim 1.5 s on localhost; each load ${loads.map((m) => `${m.presented.toFixed(0)} ms (load average ${m.load.toFixed(1)})`).join(', ')}; medians: scripts run (DOMContentLoaded) ${med((m) => m.dcl).toFixed(0)} ms, greeting's files read ${med((m) => m.sample).toFixed(0)} ms, first animated frame drawn ${med((m) => m.frame).toFixed(0)} ms (its render call ${med((m) => m.render).toFixed(0)} ms on the main thread, then the GPU process draws it and the compositor reads it back), pose ${med((m) => m.offset).toFixed(1)} deg from rest at ${med((m) => m.clock).toFixed(2)} s; the browser idle after ${med((m) => m.settled).toFixed(0)} ms on about:blank before each load; software GL (SwiftShader), 2 cores shared`,
    });
    figures.push({
      id: 'browser.first-model-take.ms',
      label: 'Page load to the first take from the models (bundle loaded, CTPLHMM synthesized)',
      value: marks.take,
      unit: 'ms',
      better: 'lower',
      note: `models loaded at ${marks.status.toFixed(0)} ms (the worker starts once the first frame is on screen); the greeting plays meanwhile; machine load average ${load.toFixed(1)}`,
    });

    // New CTPLHMM takes: with the bundled models, or (none in this build) a small bundle trained here.
    const runs = quick ? 2 : 5;
    const synthOk = () =>
      page.evaluate(
        () =>
          (globalThis as unknown as { laughDemo: { status: { synthesis: { ok: boolean } } } }).laughDemo
            .status.synthesis.ok,
      );
    let modelsNote = 'bundled models';
    if (!(await synthOk())) {
      const file = path.join(served.outDir, 'bench-bundle.json');
      fs.writeFileSync(file, serializeBundle(smallBundle()));
      await page.setInputFiles('#bundle', file);
      await page.waitForFunction(
        () =>
          (globalThis as unknown as { laughDemo: { takes: { model: string }[] } }).laughDemo.takes[0]
            ?.model === 'ctplhmm',
        null,
        { timeout: 60_000 },
      );
      modelsNote = 'a small test bundle (no models/default.json in this build)';
    }
    const hasSynthesis = await synthOk();
    let worst = 0;
    let count = 0;
    let takeMs = 0;
    for (let i = 0; i < runs; i++) {
      const t0 = await page.evaluate(() => performance.now());
      await page.evaluate(async () => {
        const seed = document.getElementById('seed') as HTMLInputElement;
        seed.value = String(Number(seed.value) + 1);
        seed.dispatchEvent(new Event('change'));
      });
      await page.waitForFunction(
        (s) =>
          (globalThis as unknown as { laughDemo: { takes: { seed: number }[] } }).laughDemo.takes[0]?.seed ===
          s,
        i + 2,
        { timeout: 60_000 },
      );
      const t1 = await page.evaluate(() => performance.now());
      takeMs += (t1 - t0) / runs;
      const lt = await page.evaluate(
        ([a, b]) =>
          (
            globalThis as unknown as { __longTasks: { start: number; duration: number }[] }
          ).__longTasks.filter((e) => e.start >= a && e.start <= b),
        [t0, t1],
      );
      count += lt.length;
      for (const e of lt) worst = Math.max(worst, e.duration);
    }
    const parts = (await page.evaluate(`(() => {
      const max = (n) => Math.max(0, ...performance.getEntriesByName(n).map((e) => e.duration));
      return { clips: max('laugh:clips'), plots: max('laugh:plots'), render: Math.max(0, ...globalThis.laughDemo.renderTimes) };
    })()`)) as { clips: number; plots: number; render: number };
    figures.push({
      id: 'browser.new-take.longtask-max.ms',
      label: `Longest main-thread task during a new take (${hasSynthesis ? `CTPLHMM synthesis, ${modelsNote}` : 'no synthesis'})`,
      value: worst,
      unit: 'ms',
      better: 'lower',
      note: `${count} long task(s) (> 50 ms) over ${runs} takes; a take took ${takeMs.toFixed(0)} ms end to end; main-thread parts (max): clips ${parts.clips.toFixed(0)} ms, plots ${parts.plots.toFixed(0)} ms, one WebGL frame ${parts.render.toFixed(0)} ms; synthesis itself runs in the worker`,
    });

    // Frame time while playing at 1280x720 (device pixel ratio 1).
    await page.click('#play');
    const seconds = quick ? 2 : 4;
    // A string, not a function: tsx would wrap the inner arrow functions in its __name helper.
    // The adaptive quality settles first (no change for 2.5 s, at most 12 s), then frames are timed.
    const frame = (await page.evaluate(`new Promise((resolve) => {
      const times = [];
      let last = performance.now();
      let end = Infinity;
      const t0 = last;
      let level = globalThis.laughDemo.quality.level;
      let changed = last;
      function settle(now) {
        const l = globalThis.laughDemo.quality.level;
        if (l !== level) { level = l; changed = now; }
        if (now - changed < 2500 && now - t0 < 12000) { requestAnimationFrame(settle); return; }
        last = now;
        end = now + ${seconds * 1000};
        requestAnimationFrame(step);
      }
      function step(now) {
        times.push(now - last);
        last = now;
        if (now < end) { requestAnimationFrame(step); return; }
        times.shift();
        const sorted = [...times].sort((a, b) => a - b);
        const c = document.getElementById('canvas');
        resolve({ mean: times.reduce((a, b) => a + b, 0) / times.length, p95: sorted[Math.floor(sorted.length * 0.95)],
          n: times.length, w: c.width, h: c.height, q: globalThis.laughDemo.quality });
      }
      requestAnimationFrame(settle);
    })`)) as {
      mean: number;
      p95: number;
      n: number;
      w: number;
      h: number;
      q: { pixelRatio: number; shadows: boolean; level: number };
    };
    figures.push({
      id: 'browser.frame-time.1280x720.ms',
      label: 'Frame time while playing, 1280x720 page, headless Chromium (SwiftShader)',
      value: frame.mean,
      unit: 'ms',
      better: 'lower',
      note: `${(1000 / frame.mean).toFixed(1)} fps, p95 ${frame.p95.toFixed(1)} ms, ${frame.n} frames, canvas ${frame.w}x${frame.h} (adaptive quality level ${frame.q.level}: pixel ratio ${frame.q.pixelRatio}, shadows ${frame.q.shadows ? 'on' : 'off'}); software GL, aim on a real GPU 60 fps`,
    });
    await context.close();

    // Live mode with Chromium's fake microphone playing a sample: the lag of the frames shown.
    const live = await browser.newContext({ viewport: { width: 1280, height: 720 } });
    const { page: lp } = await openDemo(live, served.url);
    await lp.click('#mic-live');
    await lp.waitForFunction(
      (n) =>
        (globalThis as unknown as { laughDemo: { live: { shown: unknown[] } } }).laughDemo.live.shown
          .length >= n,
      quick ? 30 : 100,
      { timeout: 120_000 },
    );
    const lv = (await lp.evaluate(`(() => {
      const l = globalThis.laughDemo.live;
      return { lags: l.shown.map((s) => s.lagMs), ctx: l.shown.map((s) => s.contextLagMs), input: l.inputLatency,
        pipeline: l.pipelineSeconds, compute: l.computeMs };
    })()`)) as { lags: number[]; ctx: number[]; input: number | null; pipeline: number; compute: number };
    const q = (v: number[], p: number) =>
      [...v].sort((a, b) => a - b)[Math.min(v.length - 1, Math.floor(p * v.length))];
    const input = (lv.input ?? 0) * 1000;
    figures.push({
      id: 'browser.live-lag.ms',
      label:
        'Live mode: microphone sound reaching the page -> render showing its frame (median of the frames shown, + the input latency the browser reports)',
      value: q(lv.lags, 0.5) + input,
      unit: 'ms',
      better: 'lower',
      note: `aim <= 150 ms; ${lv.lags.length} frames shown, p90 ${(q(lv.lags, 0.9) + input).toFixed(0)} ms; on the audio clock median ${(q(lv.ctx, 0.5) + input).toFixed(0)} ms; input latency ${input.toFixed(0)} ms; look-ahead in the pipeline ${(lv.pipeline * 1000).toFixed(0)} ms; worker time per block ${lv.compute.toFixed(2)} ms; fake microphone (a SIMULATED sample); machine load average ${os.loadavg()[0].toFixed(1)}`,
    });
    await live.close();
  } finally {
    await browser.close();
    served.stop();
  }
  return figures;
};
export default bench;

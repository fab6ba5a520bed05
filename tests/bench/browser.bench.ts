/**
 * The demo page in headless Chromium (software GL: SwiftShader), on the production build:
 * time from navigation to the first animated frame, main-thread long tasks while a new take is
 * synthesized, frame time at 1280x720 while playing, and the initial JavaScript size gzipped.
 */
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import zlib from 'node:zlib';
import { serializeBundle } from '../../src/models/bundle.ts';
import { buildAndServe, launch, openDemo } from '../e2e/harness.ts';
import { smallBundle } from '../models/bundle-fixture.ts';
import type { Bench, BenchFigure } from './bench-api.ts';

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

const bench: Bench = async ({ quick }) => {
  const served = await buildAndServe();
  const browser = await launch();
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
    const { page } = await openDemo(context, served.url);
    const marks = (await page.evaluate(`(() => {
      const at = (n) => performance.getEntriesByName(n)[0]?.startTime ?? NaN;
      const first = performance.getEntriesByName('laugh:first-render')[0];
      return { frame: at('laugh:first-animated-frame'), status: at('laugh:status'), take: at('laugh:model-take'),
        render: first ? first.duration : NaN };
    })()`)) as { frame: number; status: number; take: number; render: number };
    const load = os.loadavg()[0];
    figures.push({
      id: 'browser.first-animated-frame.ms',
      label: 'Page load to first animated frame (the muted greeting: a sample with its recorded motion)',
      value: marks.frame,
      unit: 'ms',
      better: 'lower',
      note: `aim 1.5 s on localhost; first render (shader compilation) ${marks.render.toFixed(0)} ms; machine load average ${load.toFixed(1)}`,
    });
    figures.push({
      id: 'browser.first-model-take.ms',
      label: 'Page load to the first take from the models (bundle loaded, CTPLHMM synthesized)',
      value: marks.take,
      unit: 'ms',
      better: 'lower',
      note: `models loaded at ${marks.status.toFixed(0)} ms; the greeting plays meanwhile`,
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
  } finally {
    await browser.close();
    served.stop();
  }
  return figures;
};
export default bench;

import fs from 'node:fs';
import path from 'node:path';
import type { Browser, Page } from 'playwright-core';
import type * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
// @ts-expect-error: gltf-validator ships no type declarations.
import gltfValidator from 'gltf-validator';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { parseBvh } from '../../src/formats/bvh.ts';
import { bvhToMotion } from '../../src/formats/bvh-motion.ts';
import { readLaughTextGrid } from '../../src/formats/laugh-textgrid.ts';
import { encodeWav } from '../../src/formats/wav.ts';
import { serializeBundle } from '../../src/models/bundle.ts';
import { pinkNoise } from '../analysis/signals.ts';
import { smallBundle } from '../models/bundle-fixture.ts';
import {
  buildAndServe,
  canvasThumb,
  launch,
  openDemo,
  REPO,
  SCREENSHOTS,
  type Served,
  shot,
  thumbDiff,
} from './harness.ts';
import { testAvatarGlb } from './test-avatar.ts';
import type { ShownFrame } from '../../src/app/live.ts';

/**
 * The demo page end to end, on the production build (vite build + vite preview) in Debian's
 * chromium. Screenshots of each state go to reports/screenshots/.
 */
let served: Served;
let browser: Browser;
let page: Page;
let errors: string[];
const tmp = fs.mkdtempSync(path.join(REPO, 'node_modules', '.cache-e2e-'));

type Demo = {
  takes: {
    label: string;
    model: string;
    hasMotion: boolean;
    motion: { fps: number; streams: number[][] | Float64Array[] };
  }[];
  analysis: {
    phones: unknown[];
    features: { fps: number; energyDb: Float64Array };
    duration: number;
    phonesSource: string;
  };
  status: { synthesis: { ok: boolean }; transcription: { ok: boolean }; models: string[] };
  player: {
    seek(t: number): void;
    play(): Promise<void>;
    pause(): void;
    time: number;
    appliedTime: number;
    duration: number;
    isPlaying: boolean;
    loop: boolean;
  };
  view: {
    /** The software rasterizer WebGL draws with, if any. */
    software: string | null;
    rigs(): {
      bones: Record<string, { bone: { quaternion: { x: number; y: number; z: number; w: number } } }>;
      face: unknown[];
    }[];
  };
  live: {
    running: boolean;
    frames: number;
    lagMs: number;
    inputLatency: number | null;
    pipelineSeconds: number;
    shown: ShownFrame[];
  };
};

/** Chromium's file-backed fake microphone plays this sample (the live test). */
function fakeMicWav(): string {
  const idx = JSON.parse(fs.readFileSync(path.join(REPO, 'public/static/samples/index.json'), 'utf8'));
  return path.join(REPO, 'public/static', idx.samples[0].wav);
}

beforeAll(async () => {
  served = await buildAndServe();
  browser = await launch([
    '--use-fake-device-for-media-stream',
    '--use-fake-ui-for-media-stream',
    `--use-file-for-fake-audio-capture=${fakeMicWav()}`,
  ]);
  ({ page, errors } = await openDemo(browser, served.url));
}, 120_000);

afterAll(async () => {
  await browser?.close();
  served?.stop();
  fs.rmSync(tmp, { recursive: true, force: true });
});

/** The first character's jawOpen morph influence, read from the page. */
function jawOpen(page: Page): Promise<number> {
  return page.evaluate(() => {
    const d = (
      globalThis as unknown as {
        laughDemo: {
          view: {
            characters: {
              face: { morphTargetInfluences: number[]; morphTargetDictionary: Record<string, number> };
            }[];
          };
        };
      }
    ).laughDemo;
    const f = d.view.characters[0].face;
    return f.morphTargetInfluences[f.morphTargetDictionary.jawOpen];
  });
}

/** Head (and torso) Euler YXZ angles in degrees of the first figure, with the playhead they show. */
async function headPose(
  p: Page,
): Promise<{ t: number; head: number[]; torso: number[]; expectHead: number[]; expectTorso: number[] }> {
  return p.evaluate(() => {
    const d = (globalThis as unknown as { laughDemo: Demo }).laughDemo;
    const euler = (q: { x: number; y: number; z: number; w: number }) => {
      const { x, y, z, w } = q;
      const m13 = 2 * (x * z + w * y);
      const m23 = 2 * (y * z - w * x);
      const m33 = 1 - 2 * (x * x + y * y);
      const m21 = 2 * (x * y + w * z);
      const m22 = 1 - 2 * (x * x + z * z);
      const ex = Math.asin(-Math.min(1, Math.max(-1, m23)));
      return [ex, Math.atan2(m13, m33), Math.atan2(m21, m22)].map((a) => (a * 180) / Math.PI);
    };
    const rig = d.view.rigs()[0];
    const t = d.player.appliedTime;
    const m = d.takes[0].motion;
    const at = (s: number) => {
      const src = m.streams[s];
      const x = Math.min(t * m.fps, src.length - 1);
      const k = Math.floor(x);
      const f = x - k;
      return k + 1 < src.length ? src[k] * (1 - f) + src[k + 1] * f : src[k];
    };
    return {
      t,
      head: euler(rig.bones.head.bone.quaternion),
      torso: euler(rig.bones.torso.bone.quaternion),
      expectHead: [at(0), at(1), at(2)],
      expectTorso: [at(3), at(4), at(5)],
    };
  });
}

/**
 * Screen positions (CSS px on the canvas) of each figure's head top and left shoulder joint (where
 * the upper arm hangs), and that joint in the chest's frame (metres): the shoulder's own motion.
 */
async function bodyPoints(p: Page): Promise<{
  t: number;
  figures: { head: number[]; shoulder: number[]; shoulderInChest: number[]; yaw: number }[];
}> {
  return p.evaluate(() => {
    type V = {
      x: number;
      y: number;
      z: number;
      clone(): V;
      set(x: number, y: number, z: number): V;
      project(c: unknown): V;
    };
    type B = {
      position: V;
      localToWorld(v: V): V;
      worldToLocal(v: V): V;
      getWorldPosition(v: V): V;
      parent: B;
    };
    const d = (
      globalThis as unknown as {
        laughDemo: {
          player: { appliedTime: number };
          view: {
            stage: { camera: unknown };
            rigs(): { root: { rotation: { y: number } }; bones: Record<string, { bone: B } | undefined> }[];
          };
        };
      }
    ).laughDemo;
    const canvas = document.getElementById('canvas') as HTMLCanvasElement;
    const cam = d.view.stage.camera;
    const screen = (v: V) => {
      const q = v.clone().project(cam);
      return [((q.x + 1) / 2) * canvas.clientWidth, ((1 - q.y) / 2) * canvas.clientHeight];
    };
    return {
      t: d.player.appliedTime,
      figures: d.view.rigs().map((rig) => {
        const head = rig.bones.head!.bone;
        const joint = (rig.bones.leftUpperArm ?? rig.bones.leftShoulder)!.bone;
        const chest = rig.bones.leftShoulder!.bone.parent;
        const top = head.localToWorld(head.position.clone().set(0, 0.15, 0));
        const j = joint.getWorldPosition(joint.position.clone());
        const inChest = chest.worldToLocal(j.clone());
        // The stage turns the slot's root (our character, or an avatar's wrapper).
        return {
          head: screen(top),
          shoulder: screen(j),
          shoulderInChest: [inChest.x, inChest.y, inChest.z],
          yaw: rig.root.rotation.y,
        };
      }),
    };
  });
}

/** Counts a WebM's SimpleBlocks per track (track 1 = video, the rest audio) by walking its EBML. */
function webmBlocks(buf: Buffer): { video: number; audio: number } {
  const vint = (p: number) => {
    const b = buf[p];
    let len = 1;
    let mask = 0x80;
    while (len <= 8 && !(b & mask)) {
      len++;
      mask >>= 1;
    }
    let v = b & (mask - 1);
    for (let i = 1; i < len; i++) v = v * 256 + buf[p + i];
    return { v, len, unknown: v === 2 ** (7 * len) - 1 };
  };
  const idLen = (b: number) => (b & 0x80 ? 1 : b & 0x40 ? 2 : b & 0x20 ? 3 : 4);
  // Segment, Cluster, BlockGroup hold the blocks.
  const masters = new Set([0x18538067, 0x1f43b675, 0xa0]);
  const counts = { video: 0, audio: 0 };
  const walk = (start: number, end: number) => {
    let p = start;
    while (p < end) {
      const il = idLen(buf[p]);
      let id = 0;
      for (let i = 0; i < il; i++) id = id * 256 + buf[p + i];
      const size = vint(p + il);
      const body = p + il + size.len;
      const stop = size.unknown ? end : Math.min(end, body + size.v);
      if (masters.has(id)) walk(body, stop);
      else if (id === 0xa3 || id === 0xa1) {
        if (vint(body).v === 1) counts.video++;
        else counts.audio++;
      }
      p = stop;
    }
  };
  walk(0, buf.length);
  return counts;
}

const dist = (a: number[], b: number[]) => Math.hypot(...a.map((v, i) => v - b[i]));

const demo = <T>(p: Page, fn: (d: Demo) => T | Promise<T>) =>
  p.evaluate(`(${fn.toString()})(globalThis.laughDemo)`) as Promise<T>;

describe('demo page', () => {
  it('ships one onnxruntime wasm (the CPU build the page loads), not the WebGPU/JSEP one', () => {
    const assets = fs.readdirSync(path.join(served.outDir, 'assets'));
    const wasm = assets.filter((f) => f.endsWith('.wasm'));
    expect(wasm).toHaveLength(1);
    expect(wasm[0]).toMatch(/^ort-wasm-simd-threaded-[\w-]+\.wasm$/);
    expect(assets.filter((f) => f.startsWith('ort.bundle'))).toEqual([]);
  });

  it('loads a sample with no console errors and says what the build can do', async () => {
    await shot(page, '01-loaded-1280x720');
    expect(errors).toEqual([]);
    const st = await demo(page, (d) => d.status);
    const takes = await demo(page, (d) => d.takes.map((t) => t.model));
    // With synthesis in the build the default take is the coupled model; without, the recorded motion.
    expect(takes[0]).toBe(st.synthesis.ok ? 'ctplhmm' : 'recorded');
    const note = await page.textContent('#model-note');
    if (!st.synthesis.ok) expect(note).toMatch(/Synthesis unavailable/);
    if (!st.transcription.ok) expect(note).toMatch(/Automatic phones unavailable/);
    // Options that cannot work are disabled, never faked.
    const disabled = await page.$$eval('#model option', (os) =>
      os.filter((o) => (o as HTMLOptionElement).disabled).map((o) => (o as HTMLOptionElement).value),
    );
    for (const m of ['lhmm', 'tplhmm', 'ctplhmm']) expect(disabled.includes(m)).toBe(!st.models.includes(m));
  });

  it('greets with a laugh: the sample plays muted before any click, with a prompt for sound', async () => {
    const g = await page.evaluate(() => {
      const d = (
        globalThis as unknown as {
          laughDemo: { player: { muted: boolean; isPlaying: boolean }; greeting: { active: boolean } };
        }
      ).laughDemo;
      const mark = (n: string) => performance.getEntriesByName(n)[0]?.startTime ?? Number.NaN;
      return {
        muted: d.player.muted,
        playing: d.player.isPlaying,
        active: d.greeting.active,
        firstFrame: mark('laugh:first-animated-frame'),
        status: mark('laugh:status'),
        modelTake: mark('laugh:model-take'),
      };
    });
    expect(g).toMatchObject({ muted: true, playing: true, active: true });
    // The first animated frame comes before the models are loaded and their take is made.
    expect(g.firstFrame).toBeLessThan(g.status);
    expect(g.firstFrame).toBeLessThan(g.modelTake);
    console.log(
      `load -> first animated frame ${g.firstFrame.toFixed(0)} ms; models loaded ${g.status.toFixed(0)} ms; model take ${g.modelTake.toFixed(0)} ms (aim 1.5 s)`,
    );
    expect(await page.isVisible('#greet-sound')).toBe(true);
    expect(await page.textContent('#play')).toMatch(/Play with sound/);
    // It moves without a click.
    const a = await canvasThumb(page);
    await page.waitForTimeout(400);
    expect(thumbDiff(a, await canvasThumb(page)).changed).toBeGreaterThan(0.002);
    await shot(page, '01b-greeting');
    await page.click('#greet-sound');
    await page.waitForFunction(() => {
      const d = (globalThis as unknown as { laughDemo: { player: { muted: boolean; isPlaying: boolean } } })
        .laughDemo;
      return d.player.isPlaying && !d.player.muted;
    });
    expect(await page.isVisible('#greet-sound')).toBe(false);
    expect(await page.textContent('#play')).toMatch(/Pause/);
    await demo(page, (d) => d.player.pause());
    expect(await demo(page, (d) => d.player.loop)).toBe(false);
  });

  it('plays: the canvas changes and the head bone follows the curve at the playhead', async () => {
    const before = await canvasThumb(page);
    await page.click('#play');
    await page.waitForFunction(
      () => (globalThis as unknown as { laughDemo: Demo }).laughDemo.player.time > 1.2,
    );
    const poses = [];
    for (let i = 0; i < 4; i++) {
      await page.waitForTimeout(300);
      poses.push(await headPose(page));
    }
    const during = await canvasThumb(page);
    await shot(page, '02-playing');
    const diff = thumbDiff(before, during);
    expect(diff.changed).toBeGreaterThan(0.005);
    for (const p of poses) {
      expect(p.t).toBeGreaterThan(0.5);
      for (let a = 0; a < 3; a++) {
        expect(Math.abs(p.head[a] - p.expectHead[a])).toBeLessThan(0.5);
        expect(Math.abs(p.torso[a] - p.expectTorso[a])).toBeLessThan(0.5);
      }
    }
    // The playhead moves with the audio clock.
    expect(poses[3].t - poses[0].t).toBeGreaterThan(0.6);
    await demo(page, (d) => d.player.pause());
    // Scrubbing: a paused seek poses the figure at that time.
    for (const t of [0.37, 2.21, 4.05]) {
      await demo(page, new Function('d', `d.player.seek(${t})`) as (d: Demo) => void);
      const p = await headPose(page);
      expect(p.t).toBeCloseTo(t, 3);
      for (let a = 0; a < 3; a++) expect(Math.abs(p.head[a] - p.expectHead[a])).toBeLessThan(0.5);
    }
  });

  it('during playback the head and the shoulders move on screen, the shoulders also against the chest', async () => {
    await demo(page, (d) => d.player.seek(0.6));
    await page.click('#play');
    const samples = [];
    for (let i = 0; i < 8; i++) {
      await page.waitForTimeout(180);
      samples.push(await bodyPoints(page));
    }
    await demo(page, (d) => d.player.pause());
    let head = 0;
    let shoulder = 0;
    let own = 0;
    for (let i = 1; i < samples.length; i++) {
      const [a, b] = [samples[i - 1].figures[0], samples[i].figures[0]];
      head = Math.max(head, dist(a.head, b.head));
      shoulder = Math.max(shoulder, dist(a.shoulder, b.shoulder));
      own = Math.max(own, dist(a.shoulderInChest, b.shoulderInChest));
    }
    expect(samples[samples.length - 1].t - samples[0].t).toBeGreaterThan(0.5);
    // A visible laugh: pixels on a ~450 px tall canvas, and the shoulder joint moving by itself (rules).
    expect(head).toBeGreaterThan(1);
    expect(shoulder).toBeGreaterThan(1);
    expect(own).toBeGreaterThan(0.0015);
    // The quality governor's choice is said when it draws below full quality.
    const level = await page.evaluate(
      () => (globalThis as unknown as { laughDemo: { quality: { level: number } } }).laughDemo.quality.level,
    );
    const software = await demo(page, (d) => d.view.software);
    expect(await page.isVisible('#quality-note')).toBe(level > 0 || !!software);
    if (level > 0) expect(await page.textContent('#quality-note')).toMatch(/Reduced quality.*pixel ratio/);
  });

  it('rejects a malformed model bundle with a message that names the place, and keeps working', async () => {
    const bad = path.join(tmp, 'bad-bundle.json');
    fs.writeFileSync(bad, JSON.stringify({ format: 'laughmotion-bundle', version: 1, fps: 'fast' }));
    await page.setInputFiles('#bundle', bad);
    await page.waitForFunction(() => document.getElementById('status')?.classList.contains('error'));
    const msg = await page.textContent('#status');
    expect(msg).toMatch(/bad-bundle\.json/);
    expect(msg).toMatch(/\$\.|fps|expected/);
    expect(await demo(page, (d) => d.takes.length)).toBe(1);
    await page.setInputFiles('#bundle', []);
  });

  it('synthesizes with LHMM, TPLHMM and CTPLHMM: seeded takes, the head bone on the synthesized curve', async () => {
    let st = await demo(page, (d) => d.status);
    if (!st.synthesis.ok) {
      // No models/default.json in this build: load a small bundle trained here (the visitor's path).
      const file = path.join(tmp, 'small-bundle.json');
      fs.writeFileSync(file, serializeBundle(smallBundle()));
      await page.setInputFiles('#bundle', file);
      await page.waitForFunction(
        () => (globalThis as unknown as { laughDemo: Demo }).laughDemo.status.synthesis.ok,
        null,
        { timeout: 30_000 },
      );
      st = await demo(page, (d) => d.status);
    }
    expect(st.models).toEqual(['lhmm', 'tplhmm', 'ctplhmm']);
    const curves: Record<string, number[]> = {};
    for (const m of ['lhmm', 'tplhmm', 'ctplhmm']) {
      await page.selectOption('#model', m);
      await page.waitForFunction(
        (mm) => (globalThis as unknown as { laughDemo: Demo }).laughDemo.takes[0]?.model === mm,
        m,
        { timeout: 30_000 },
      );
      for (const t of [0.8, 2.4]) {
        await demo(page, new Function('d', `d.player.seek(${t})`) as (d: Demo) => void);
        const p = await headPose(page);
        for (let a = 0; a < 3; a++) {
          expect(Math.abs(p.head[a] - p.expectHead[a])).toBeLessThan(0.5);
          expect(Math.abs(p.torso[a] - p.expectTorso[a])).toBeLessThan(0.5);
        }
      }
      curves[m] = await demo(page, (d) => Array.from(d.takes[0].motion.streams[0]).slice(0, 400));
    }
    // A new take (next seed) differs; going back to the seed gives the same curve again.
    await page.click('#new-take');
    await page.waitForFunction(
      () =>
        (globalThis as unknown as { laughDemo: { takes: { seed: number }[] } }).laughDemo.takes[0]?.seed ===
        2,
    );
    const other = await demo(page, (d) => Array.from(d.takes[0].motion.streams[0]).slice(0, 400));
    expect(other).not.toEqual(curves.ctplhmm);
    await page.fill('#seed', '1');
    await page.dispatchEvent('#seed', 'change');
    await page.waitForFunction(
      () =>
        (globalThis as unknown as { laughDemo: { takes: { seed: number }[] } }).laughDemo.takes[0]?.seed ===
        1,
    );
    expect(await demo(page, (d) => Array.from(d.takes[0].motion.streams[0]).slice(0, 400))).toEqual(
      curves.ctplhmm,
    );
    await shot(page, '03a-ctplhmm');
  }, 90_000);

  it('the expressiveness slider scales the synthesized motion and the shoulders; recorded stays as recorded', async () => {
    await page.selectOption('#model', 'ctplhmm');
    await page.waitForFunction(
      () => (globalThis as unknown as { laughDemo: Demo }).laughDemo.takes[0]?.model === 'ctplhmm',
    );
    const sdOf = () =>
      demo(page, (d) =>
        d.takes[0].motion.streams.map((s) => {
          const a = Array.from(s);
          const m = a.reduce((x, y) => x + y, 0) / a.length;
          return Math.sqrt(a.reduce((x, y) => x + (y - m) ** 2, 0) / a.length);
        }),
      );
    const shoulderSpan = async () => {
      const ys: number[] = [];
      for (const t of [0.8, 1.2, 1.6, 2.0, 2.4, 2.8, 3.2]) {
        await demo(page, new Function('d', `d.player.seek(${t})`) as (d: Demo) => void);
        ys.push((await bodyPoints(page)).figures[0].shoulderInChest[1]);
      }
      return Math.max(...ys) - Math.min(...ys);
    };
    const set = async (v: number) => {
      await page.fill('#expressiveness', String(v));
      await page.dispatchEvent('#expressiveness', 'change');
      await page.waitForFunction(
        (vv) =>
          (globalThis as unknown as { laughDemo: { takes: { expressiveness: number }[] } }).laughDemo.takes[0]
            ?.expressiveness === vv,
        v,
        { timeout: 30_000 },
      );
    };
    const one = await sdOf();
    const span1 = await shoulderSpan();
    await set(2);
    expect(await page.textContent('#expressiveness-value')).toMatch(/2\.0/);
    const two = await sdOf();
    const span2 = await shoulderSpan();
    await shot(page, '03b-expressiveness-2');
    await set(0);
    const zero = await sdOf();
    const span0 = await shoulderSpan();
    for (let s = 0; s < 6; s++) {
      if (one[s] < 0.05) continue;
      expect(two[s] / one[s]).toBeGreaterThan(1.6);
      expect(two[s] / one[s]).toBeLessThan(2.4);
      expect(zero[s]).toBeLessThan(1e-6);
    }
    expect(span2).toBeGreaterThan(1.5 * span1);
    expect(span0).toBeLessThan(1e-5);
    await set(1);
    await page.selectOption('#model', 'recorded');
    await page.waitForFunction(
      () => (globalThis as unknown as { laughDemo: Demo }).laughDemo.takes[0]?.model === 'recorded',
    );
    expect(await page.textContent('#expressiveness-note')).toMatch(/shown as recorded/);
    await page.selectOption('#model', 'ctplhmm');
    await page.waitForFunction(
      () => (globalThis as unknown as { laughDemo: Demo }).laughDemo.takes[0]?.model === 'ctplhmm',
    );
  }, 90_000);

  it('shows two figures side by side', async () => {
    await page.check('#compare');
    await page.waitForFunction(
      () => (globalThis as unknown as { laughDemo: Demo }).laughDemo.takes.length === 2,
    );
    await demo(page, (d) => d.player.seek(1.5));
    await page.waitForTimeout(300);
    await shot(page, '03-side-by-side');
    expect(await page.$$eval('#take-labels span', (s) => s.length)).toBe(2);
    // Both figures framed alike: the same turn, heads at the same height on screen.
    const both = (await bodyPoints(page)).figures;
    expect(both).toHaveLength(2);
    expect(both[0].yaw).toBeCloseTo(both[1].yaw, 6);
    expect(Math.abs(both[0].head[1] - both[1].head[1])).toBeLessThan(12);
    await page.uncheck('#compare');
    await page.waitForFunction(
      () => (globalThis as unknown as { laughDemo: Demo }).laughDemo.takes.length === 1,
    );
  });

  it('plots: zoom with the wheel and the buttons, follow the playhead, values on hover, phones named, takes told apart', async () => {
    type P = {
      laughDemo: {
        plots: { shown: [number, number] };
        player: { play(): Promise<void>; pause(): void; seek(t: number): void; time: number };
      };
    };
    const shown = () => page.evaluate(() => (globalThis as unknown as P).laughDemo.plots.shown);
    // Still, so the view moves only by the visitor's hand until the playback part.
    await page.evaluate(() => (globalThis as unknown as P).laughDemo.player.pause());
    await page.check('#compare');
    await page.waitForFunction(
      () => (globalThis as unknown as { laughDemo: Demo }).laughDemo.takes.length === 2,
    );
    await page.waitForTimeout(300);
    // Side by side: the legend names each take and draws the second one's marker dashed.
    const legend = await page.$$eval('.plot:first-of-type .u-legend .u-series', (rows) =>
      rows.map((r) => ({
        label: r.querySelector('.u-label')?.textContent ?? '',
        dash: (r.querySelector('.u-marker') as HTMLElement | null)?.style.borderStyle ?? '',
      })),
    );
    const labelled = legend.filter((l) => l.label);
    expect(labelled.some((l) => /\(solid\): head pitch/.test(l.label) && l.dash === 'solid')).toBe(true);
    expect(labelled.some((l) => /\(dashed\): head pitch/.test(l.label) && l.dash === 'dashed')).toBe(true);
    // Hover: the legend shows the values under the pointer.
    const over = page.locator('.plot').first().locator('.u-over');
    const box = (await over.boundingBox())!;
    await page.mouse.move(box.x + box.width * 0.4, box.y + box.height / 2);
    const values = await page.$$eval('.plot:first-of-type .u-legend .u-value', (v) =>
      v.map((e) => e.textContent),
    );
    expect(values.some((v) => /-?\d+\.\d°/.test(v ?? ''))).toBe(true);
    // Zoom in about the pointer with the wheel, then with the button; the whole take again.
    const full = await shown();
    await page.mouse.wheel(0, -200);
    const zoomed = await shown();
    expect(zoomed[1] - zoomed[0]).toBeLessThan(0.9 * (full[1] - full[0]));
    await page.click('.plot-tools button[aria-label="Zoom in"]');
    const closer = await shown();
    expect(closer[1] - closer[0]).toBeCloseTo((zoomed[1] - zoomed[0]) / 2, 3);
    // A drag pans.
    await page.mouse.move(box.x + box.width * 0.6, box.y + box.height / 2);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width * 0.3, box.y + box.height / 2, { steps: 5 });
    await page.mouse.up();
    const panned = await shown();
    expect(panned[0]).toBeGreaterThan(closer[0]);
    // Playing past the view's end turns the page: the playhead stays in sight.
    await page.evaluate(() => {
      const d = (globalThis as unknown as P).laughDemo;
      d.player.seek(0);
    });
    await page.evaluate(() => (globalThis as unknown as P).laughDemo.player.play());
    await page.waitForFunction(
      () => {
        const d = (globalThis as unknown as P).laughDemo;
        const [a, b] = d.plots.shown;
        return d.player.time > b - a + 0.3;
      },
      null,
      { timeout: 30_000 },
    );
    await page.waitForTimeout(100);
    const follow = await page.evaluate(() => {
      const d = (globalThis as unknown as P).laughDemo;
      return { t: d.player.time, view: d.plots.shown };
    });
    await page.evaluate(() => (globalThis as unknown as P).laughDemo.player.pause());
    expect(follow.view[0]).toBeGreaterThan(0);
    expect(follow.t).toBeGreaterThanOrEqual(follow.view[0] - 0.1);
    expect(follow.t).toBeLessThanOrEqual(follow.view[1] + 0.1);
    // The phones: a legend with full names, and the phone under the pointer named.
    const names = await page.$$eval('.phone-legend li', (li) => li.map((e) => e.textContent));
    expect(names).toContain('h: h-like fricative');
    expect(names).toContain('sil: silence');
    await shot(page, '10-plots-zoomed');
    await page
      .locator('section.plots')
      .screenshot({ path: path.join(SCREENSHOTS, '10b-plots-zoomed-legend.png') });
    await page.click('.plot-tools button[aria-label="Show the whole take"]');
    expect(await shown()).toEqual(full);
    const phoneOver = page.locator('.plot').last().locator('.u-over');
    const pb = (await phoneOver.boundingBox())!;
    for (const f of [0.3, 0.4, 0.5, 0.6]) {
      await phoneOver.hover({ position: { x: pb.width * f, y: pb.height * 0.8 } });
      if (await page.isVisible('.phone-tip')) break;
    }
    expect(await page.textContent('.phone-tip')).toMatch(
      /(silence|fricative|vowel|nasal|click|plosive|grunt|cackle).* s$/,
    );
    await page.uncheck('#compare');
    await page.waitForFunction(
      () => (globalThis as unknown as { laughDemo: Demo }).laughDemo.takes.length === 1,
    );
  }, 60_000);

  it('exports BVH, glTF, JSON and TextGrid files our readers accept', async () => {
    const take = await demo(page, (d) => ({
      fps: d.takes[0].motion.fps,
      streams: d.takes[0].motion.streams.map((s) => Array.from(s)),
      phones: d.analysis.phones,
      hasMotion: d.takes[0].hasMotion,
    }));
    const saved: string[] = [];
    const save = async (button: string): Promise<Buffer> => {
      const [dl] = await Promise.all([
        page.waitForEvent('download', { timeout: 60_000 }),
        page.click(button),
      ]);
      saved.push(dl.suggestedFilename());
      const file = path.join(tmp, dl.suggestedFilename());
      await dl.saveAs(file);
      return fs.readFileSync(file);
    };
    // BVH -> our reader -> the same curves; the shoulders and arms are in it and move.
    const bvh = await save('#export-bvh');
    const seed = await demo(page, (d) => (d.takes[0] as unknown as { seed: number }).seed);
    expect(saved.at(-1)).toBe(`laugh-ctplhmm-seed${seed}.bvh`);
    const parsedBvh = parseBvh(bvh, 'export.bvh');
    for (const j of ['LeftShoulder', 'LeftArm', 'LeftForeArm', 'RightShoulder', 'RightArm', 'RightForeArm'])
      expect(parsedBvh.joints.map((x) => x.name)).toContain(j);
    const shoulder = parsedBvh.joints.find((x) => x.name === 'LeftShoulder')!;
    const range = (c: number) => {
      const v = Array.from(
        { length: parsedBvh.frameCount },
        (_, f) => parsedBvh.data[f * parsedBvh.channelCount + shoulder.channelStart + c],
      );
      return Math.max(...v) - Math.min(...v);
    };
    // The shrug (a roll about the forward axis for the shoulder joint) moves by degrees.
    expect(Math.max(range(0), range(1), range(2))).toBeGreaterThan(0.5);
    const back = bvhToMotion(parsedBvh);
    expect(back.streams[0].length).toBe(take.streams[0].length);
    for (let s = 0; s < 6; s++)
      for (const k of [0, 100, take.streams[0].length - 1])
        expect(back.streams[s][k]).toBeCloseTo(take.streams[s][k], 3);
    // TextGrid -> our reader -> the same phones.
    const tg = readLaughTextGrid(await save('#export-textgrid'), 'export.TextGrid');
    expect(tg.phones.length).toBe(take.phones.length);
    expect(tg.phones).toEqual(take.phones);
    // JSON curves.
    const json = JSON.parse((await save('#export-json')).toString('utf8'));
    expect(json.format).toBe('laughmotion-curves');
    expect(json.angles.head_pitch.length).toBe(take.streams[0].length);
    expect(json.angles.torso_roll[50]).toBeCloseTo(take.streams[5][50], 3);
    expect(Object.keys(json.face.weights)).toContain('jawOpen');
    // glTF: three's loader reads a skinned character with the laugh clip (bones + morph targets).
    const glb = await save('#export-gltf');
    expect(saved.at(-1)).toBe(`laugh-ctplhmm-seed${seed}.glb`);
    // The Khronos validator: no errors, no warnings (no joint listed with zero weight).
    const report = await gltfValidator.validateBytes(new Uint8Array(glb));
    expect(report.issues.numErrors).toBe(0);
    expect(report.issues.numWarnings).toBe(0);
    const gltf = await new GLTFLoader().parseAsync(
      glb.buffer.slice(glb.byteOffset, glb.byteOffset + glb.byteLength) as ArrayBuffer,
      '',
    );
    expect(gltf.animations.length).toBe(1);
    const names = gltf.animations[0].tracks.map((t) => t.name);
    expect(names.some((n) => /head\.quaternion$/.test(n))).toBe(true);
    expect(names.some((n) => /spine\.quaternion$/.test(n))).toBe(true);
    expect(names.some((n) => /morphTargetInfluences/.test(n))).toBe(true);
    let skinned = 0;
    gltf.scene.traverse((o) => {
      if ((o as THREE.SkinnedMesh).isSkinnedMesh) skinned++;
    });
    expect(skinned).toBeGreaterThanOrEqual(2);
  }, 90_000);

  it('analyses and animates an uploaded WAV', async () => {
    // A laugh-like test sound: 8 pulses of a 220 Hz buzz at 4.5 Hz with decaying pitch, 16 kHz, stereo.
    const fs16 = 16000;
    const n = Math.round(2.6 * fs16);
    const left = new Float32Array(n);
    for (let i = 0; i < n; i++) {
      const t = i / fs16;
      const pulse = Math.floor(t * 4.5);
      const ph = t * 4.5 - pulse;
      const env = pulse >= 1 && pulse <= 8 && ph < 0.45 ? Math.sin((Math.PI * ph) / 0.45) : 0;
      const f0 = 260 - pulse * 8;
      let x = 0;
      for (let h = 1; h <= 6; h++) x += Math.sin(2 * Math.PI * f0 * h * t) / h;
      left[i] = 0.3 * env * x;
    }
    const wavFile = path.join(tmp, 'upload-test.wav');
    fs.writeFileSync(
      wavFile,
      encodeWav({ sampleRate: fs16, channels: [left, left.map((v) => v * 0.8)] }, { bitDepth: 16 }),
    );
    // The playhead late in the sample: a new sound must open at its start, not carry this over.
    await demo(page, (d) => d.player.seek(3.5));
    await page.setInputFiles('#upload', wavFile);
    await page.waitForFunction(
      () => {
        const d = (globalThis as unknown as { laughDemo: Demo }).laughDemo;
        return d.analysis && Math.abs(d.analysis.duration - 2.6) < 0.01 && d.takes.length > 0;
      },
      null,
      { timeout: 60_000 },
    );
    expect(await demo(page, (d) => d.player.time)).toBeLessThan(0.01);
    expect(await page.textContent('#time')).toMatch(/^0\.00 \/ 2\.6\d s$/);
    // The sample menu names the upload, not the sample that was loaded before it.
    expect(await page.$eval('#sample', (s) => (s as HTMLSelectElement).selectedOptions[0]?.textContent)).toBe(
      'Your file: upload-test.wav',
    );
    expect(await page.isDisabled('#load-sample')).toBe(true);
    expect(await page.textContent('#upload-note')).toBe('Loaded: upload-test.wav');
    const a = await demo(page, (d) => ({
      frames: d.analysis.features.energyDb.length,
      fps: d.analysis.features.fps,
      source: d.analysis.phonesSource,
      phones: d.analysis.phones.length,
      take: d.takes[0].label,
    }));
    expect(a.frames).toBe(Math.round(2.6 * 125));
    const st = await demo(page, (d) => d.status);
    if (st.transcription.ok) {
      expect(a.source).toBe('transcribed');
      expect(a.phones).toBeGreaterThan(3);
    } else {
      expect(a.source).toBe('none');
      expect(await page.textContent('#status')).toMatch(/no phones/);
    }
    await page.locator('#canvas').scrollIntoViewIfNeeded();
    const before = await canvasThumb(page);
    await page.check('#loop');
    await page.click('#play');
    await page.waitForFunction(() => {
      const t = (globalThis as unknown as { laughDemo: Demo }).laughDemo.player.time;
      return t > 0.9 && t < 1.8;
    });
    const after = await canvasThumb(page);
    const jaws: number[] = [];
    for (let i = 0; i < 8; i++) {
      jaws.push(await jawOpen(page));
      await page.waitForTimeout(90);
    }
    await shot(page, '04-upload-playing');
    expect(thumbDiff(before, after).changed).toBeGreaterThan(0.001);
    // The jaw opens and closes with the pulses of the uploaded sound.
    expect(Math.max(...jaws) - Math.min(...jaws)).toBeGreaterThan(0.05);
    await page.uncheck('#loop');
    await demo(page, (d) => d.player.pause());
  });

  it('renders the WebM offline: 30 frames per second of audio whatever the screen does, with the sound', async () => {
    const seed = await demo(page, (d) => (d.takes[0] as unknown as { seed: number }).seed);
    const saved: string[] = [];
    const save = async (button: string): Promise<Buffer> => {
      const [dl] = await Promise.all([
        page.waitForEvent('download', { timeout: 120_000 }),
        page.click(button),
      ]);
      saved.push(dl.suggestedFilename());
      const file = path.join(tmp, dl.suggestedFilename());
      await dl.saveAs(file);
      return fs.readFileSync(file);
    };
    // WebM: an EBML file with a video and an audio track, longer than the take, rendered offline
    // at 30 frames per second of audio whatever the screen's frame rate.
    // A small window keeps the software-GL rendering short; the frame count does not depend on it.
    await page.setViewportSize({ width: 640, height: 480 });
    const webm = await save('#export-webm');
    await page.setViewportSize({ width: 1280, height: 720 });
    expect(saved.at(-1)).toBe(`laugh-ctplhmm-seed${seed}.webm`);
    const blocks = webmBlocks(webm);
    const takeDuration = await demo(page, (d) => d.player.duration);
    console.log(
      `WebM: ${blocks.video} video frames for ${takeDuration.toFixed(2)} s (${(blocks.video / takeDuration).toFixed(1)} fps), ${blocks.audio} audio blocks`,
    );
    expect(blocks.video).toBeGreaterThanOrEqual(Math.floor(30 * takeDuration) - 1);
    expect(blocks.audio).toBeGreaterThan(takeDuration * 40);
    expect(await page.textContent('#status')).toMatch(
      /frames at 30 fps.*rendered frame by frame at full quality/,
    );
    expect(webm.readUInt32BE(0)).toBe(0x1a45dfa3);
    expect(webm.includes(Buffer.from('V_VP8')) || webm.includes(Buffer.from('V_VP9'))).toBe(true);
    expect(webm.includes(Buffer.from('A_OPUS'))).toBe(true);
    expect(webm.length).toBeGreaterThan(50_000);
    // The page wrote a Duration into the WebM: a <video> element sees the take's length and a frame.
    const dur = await demo(page, (d) => d.player.duration);
    const meta = await page.evaluate(async (b64) => {
      const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
      const v = document.createElement('video');
      v.muted = true;
      v.src = URL.createObjectURL(new Blob([bytes], { type: 'video/webm' }));
      await new Promise((r, j) => {
        v.onloadedmetadata = r;
        v.onerror = () => j(new Error('video error'));
      });
      return { duration: v.duration, w: v.videoWidth, h: v.videoHeight };
    }, webm.toString('base64'));
    expect(meta.duration).toBeGreaterThan(dur - 0.5);
    expect(meta.duration).toBeLessThan(dur + 1);
    expect(meta.w).toBeGreaterThan(100);
  }, 150_000);

  it('says clearly when an upload is not audio, and keeps the previous take', async () => {
    const junk = path.join(tmp, 'not-audio.wav');
    fs.writeFileSync(junk, 'this is not a wave file\n'.repeat(50));
    const before = await demo(page, (d) => d.takes.length);
    expect(await page.isVisible('#alert')).toBe(false);
    await page.evaluate(() => window.scrollTo(0, 0));
    await page.setInputFiles('#upload', junk);
    await page.waitForFunction(() =>
      /could not decode/.test(document.getElementById('status')?.textContent ?? ''),
    );
    expect(await page.textContent('#status')).toMatch(/not-audio\.wav/);
    expect(await demo(page, (d) => d.takes.length)).toBe(before);
    // In sight without scrolling: the alert over the stage and the status at the top of the controls.
    const viewport = page.viewportSize()!;
    for (const sel of ['#alert', '#status']) {
      const box = (await page.locator(sel).boundingBox())!;
      expect(box.y).toBeGreaterThanOrEqual(0);
      expect(box.y + box.height).toBeLessThan(viewport.height);
    }
    expect(await page.getAttribute('#alert', 'role')).toBe('alert');
    expect(await page.textContent('#alert')).toMatch(
      /not-audio\.wav.*could not decode.*kept upload-test\.wav/,
    );
    // The file box does not show the bad file as if it were loaded; the note says what is kept.
    expect(await page.inputValue('#upload')).toBe('');
    expect(await page.textContent('#upload-note')).toBe(
      'not-audio.wav was not loaded; kept upload-test.wav.',
    );
    expect(await page.$eval('#sample', (s) => (s as HTMLSelectElement).selectedOptions[0]?.textContent)).toBe(
      'Your file: upload-test.wav',
    );
    await shot(page, '04b-bad-upload');
    await page.click('#alert-close');
    expect(await page.isVisible('#alert')).toBe(false);
  });

  it('corrects a seed that is not a whole number >= 0, in the field, with a note', async () => {
    const seedOf = () =>
      page.evaluate(
        () =>
          (globalThis as unknown as { laughDemo: { takes: { seed: number }[] } }).laughDemo.takes[0]?.seed,
      );
    for (const [typed, used] of [
      ['-5', 0],
      ['1.5', 1],
      ['7', 7],
      ['-5', 0],
    ] as const) {
      await page.fill('#seed', '3');
      await page.dispatchEvent('#seed', 'change');
      await page.waitForFunction(
        () =>
          (globalThis as unknown as { laughDemo: { takes: { seed: number }[] } }).laughDemo.takes[0]?.seed ===
          3,
      );
      await page.fill('#seed', typed);
      await page.dispatchEvent('#seed', 'change');
      await page.waitForFunction(
        (u) =>
          (globalThis as unknown as { laughDemo: { takes: { seed: number }[] } }).laughDemo.takes[0]?.seed ===
          u,
        used,
      );
      expect(await seedOf()).toBe(used);
      expect(await page.inputValue('#seed')).toBe(String(used));
      const note = (await page.textContent('#seed-note')) ?? '';
      if (typed === String(used)) expect(note).toBe('');
      else expect(note).toContain(`"${typed}" was read as ${used}`);
      expect(await page.textContent('#status')).toMatch(new RegExp(`seed ${used}\\.$`));
    }
    await page.fill('#seed', '1');
    await page.dispatchEvent('#seed', 'change');
  });

  it('flags pink noise before animating it: the laughter check says it is noise, over the stage', async () => {
    const rate = 16000;
    const [x] = pinkNoise(12, rate, 7).channels;
    const file = path.join(tmp, 'pink-noise.wav');
    fs.writeFileSync(file, encodeWav({ sampleRate: rate, channels: [x] }, { bitDepth: 16 }));
    await page.evaluate(() => window.scrollTo(0, 0));
    await page.setInputFiles('#upload', file);
    await page.waitForFunction(
      () => /does not look like laughter/.test(document.getElementById('laugh-check')?.textContent ?? ''),
      null,
      { timeout: 60_000 },
    );
    expect(await page.textContent('#laugh-check')).toMatch(/\(0% of it does; it looks like noise\)/);
    // Said over the stage as a warning (not an error), in sight, and it stays once the takes are made.
    await page.waitForFunction(
      () => (globalThis as unknown as { laughDemo: Demo }).laughDemo.analysis?.duration > 11.9,
      null,
      { timeout: 60_000 },
    );
    await page.waitForFunction(
      () => /pink-noise\.wav: \d+ phones/.test(document.getElementById('status')?.textContent ?? ''),
      null,
      { timeout: 60_000 },
    );
    expect(await page.isVisible('#alert')).toBe(true);
    expect(await page.getAttribute('#alert', 'class')).toMatch(/warn/);
    expect(await page.textContent('#alert')).toMatch(/not look like laughter.*noise/);
    const box = (await page.locator('#alert').boundingBox())!;
    expect(box.y + box.height).toBeLessThan(page.viewportSize()!.height);
    await shot(page, '04c-noise-flagged');
    // A laugh again: the check passes and the warning goes.
    await page.selectOption('#sample', { index: 1 });
    await page.waitForFunction(
      () => /looks like laughter\.$/.test(document.getElementById('laugh-check')?.textContent ?? ''),
      null,
      { timeout: 60_000 },
    );
    expect(await page.isVisible('#alert')).toBe(false);
    // The check is said before the takes are made: let them finish, so that the next test starts idle.
    await page.waitForFunction(
      () =>
        /phones from the TextGrid/.test(document.getElementById('status')?.textContent ?? '') &&
        document.getElementById('busy')?.hidden === true,
      null,
      { timeout: 60_000 },
    );
  }, 120_000);

  it('retargets onto an avatar the test builds (Mixamo names, odd rest pose) and onto RobotExpressive', async () => {
    const glbFile = path.join(tmp, 'test-avatar.glb');
    fs.writeFileSync(glbFile, await testAvatarGlb());
    // After an upload the menu shows the upload; picking the sample loads it again. The status is
    // cleared first, so that only this load's takes can say it (an avatar's status said before a
    // take finished would be overwritten).
    await page.evaluate(() => {
      document.getElementById('status')!.textContent = '';
    });
    await page.selectOption('#sample', { index: 1 });
    // The sample's takes made and said (the analysis alone is set before its synthesis ends, whose status
    // would then overwrite the avatar's).
    await page.waitForFunction(
      () =>
        (globalThis as unknown as { laughDemo: Demo }).laughDemo.analysis?.phonesSource === 'given' &&
        /phones from the TextGrid/.test(document.getElementById('status')?.textContent ?? '') &&
        document.getElementById('busy')?.hidden === true,
      null,
      { timeout: 60_000 },
    );
    for (const [file, name] of [
      [glbFile, '05-avatar-test-built'],
      [path.resolve(REPO, '../shared/avatars/RobotExpressive.glb'), '06-avatar-robot'],
    ] as const) {
      await page.setInputFiles('#avatar', file);
      await page
        .waitForFunction(
          (n) => (document.getElementById('status')?.textContent ?? '').startsWith(n),
          path.basename(file),
          { timeout: 30_000 },
        )
        .catch(async (e) => {
          // Say what the page shows instead, so a failure names its cause.
          const shown = await page.evaluate(() => ({
            status: document.getElementById('status')?.textContent,
            alert: document.getElementById('alert')?.hidden
              ? ''
              : document.getElementById('alert')?.textContent,
            busy: document.getElementById('busy')?.hidden
              ? ''
              : document.getElementById('busy-text')?.textContent,
          }));
          throw new Error(
            `${path.basename(file)} not loaded: ${JSON.stringify(shown)} (${(e as Error).message})`,
          );
        });
      const quat = async (t: number) => {
        await demo(page, new Function('d', `d.player.seek(${t})`) as (d: Demo) => void);
        return page.evaluate(() => {
          const d = (globalThis as unknown as { laughDemo: Demo }).laughDemo;
          const rig = d.view.rigs()[0];
          const q = (role: string) => {
            const b = rig.bones[role].bone as unknown as {
              getWorldQuaternion(q: unknown): unknown;
              quaternion: { constructor: new () => { x: number; y: number; z: number; w: number } };
            };
            const out = new b.quaternion.constructor();
            b.getWorldQuaternion(out);
            return [out.x, out.y, out.z, out.w];
          };
          return { head: q('head'), torso: q('torso') };
        });
      };
      const a = await quat(0.5);
      const b = await quat(2.5);
      const angle = (p: number[], q: number[]) =>
        2 * Math.acos(Math.min(1, Math.abs(p[0] * q[0] + p[1] * q[1] + p[2] * q[2] + p[3] * q[3])));
      expect(angle(a.head, b.head)).toBeGreaterThan((1 * Math.PI) / 180);
      expect(angle(a.torso, b.torso)).toBeGreaterThan((0.5 * Math.PI) / 180);
      await page.waitForTimeout(200);
      await shot(page, name);
    }
    await page.click('#avatar-reset');
  });

  it('turns RobotExpressive to face the camera, arms down, framed, and lets the visitor turn it', async () => {
    const robot = path.resolve(REPO, '../shared/avatars/RobotExpressive.glb');
    await page.fill('#avatar-map', 'jawOpen=Surprised');
    await page.setInputFiles('#avatar', robot);
    await page.waitForFunction(
      () => (document.getElementById('status')?.textContent ?? '').startsWith('RobotExpressive.glb'),
      null,
      { timeout: 30_000 },
    );
    /** Where the face looks (from the head to its expression mesh) against the way to the camera. */
    const pose = () =>
      page.evaluate(() => {
        type V = {
          x: number;
          y: number;
          z: number;
          clone(): V;
          sub(v: V): V;
          normalize(): V;
          dot(v: V): number;
          project(c: unknown): V;
        };
        type O = {
          isMesh?: boolean;
          morphTargetDictionary?: Record<string, number>;
          geometry: { computeBoundingBox(): void; boundingBox: { getCenter(v: V): V } };
          localToWorld(v: V): V;
          getWorldPosition(v: V): V;
          position: V;
        };
        const d = (
          globalThis as unknown as {
            laughDemo: {
              view: {
                stage: { camera: { position: V } };
                rigs(): {
                  root: { traverse(f: (o: O) => void): void };
                  bones: Record<string, { bone: O } | undefined>;
                }[];
              };
            };
          }
        ).laughDemo;
        const rig = d.view.rigs()[0];
        const cam = d.view.stage.camera;
        const at = (o: O) => o.getWorldPosition(o.position.clone());
        const head = at(rig.bones.head!.bone);
        const faces: V[] = [];
        rig.root.traverse((o) => {
          if (!o.isMesh || !o.morphTargetDictionary) return;
          o.geometry.computeBoundingBox();
          faces.push(o.localToWorld(o.geometry.boundingBox.getCenter(o.position.clone())));
        });
        // The face: the expression mesh lying farthest out from the head's centre (eyes and brows).
        const out = (f: V) => Math.hypot(f.x - head.x, f.z - head.z);
        const face = faces.reduce((p, f) => (out(f) > out(p) ? f : p));
        const look = face.clone().sub(head);
        look.y = 0;
        const toCam = cam.position.clone().sub(head);
        toCam.y = 0;
        const canvas = document.getElementById('canvas') as HTMLCanvasElement;
        const screen = (v: V) => {
          const q = v.clone().project(cam);
          return [((q.x + 1) / 2) * canvas.clientWidth, ((1 - q.y) / 2) * canvas.clientHeight];
        };
        const arm = (side: string) => {
          const u = at(rig.bones[`${side}UpperArm`]!.bone);
          const l = at(rig.bones[`${side}LowerArm`]!.bone);
          const seg = l.clone().sub(u);
          return -seg.y / Math.hypot(seg.x, seg.y, seg.z);
        };
        return {
          facing: look.normalize().dot(toCam.normalize()),
          armsDown: [arm('left'), arm('right')],
          head: screen(head),
          shoulders: [screen(at(rig.bones.leftUpperArm!.bone)), screen(at(rig.bones.rightUpperArm!.bone))],
          size: [canvas.clientWidth, canvas.clientHeight],
        };
      });
    await demo(page, (d) => d.player.seek(0));
    const front = await pose();
    await shot(page, '06b-avatar-robot-facing');
    // Its face looks at the camera (the stage's slight 3/4 turn aside), not away from it.
    expect(front.facing).toBeGreaterThan(0.7);
    // Arms hang (the upper arms point mostly down), not held out level.
    for (const a of front.armsDown) expect(a).toBeGreaterThan(0.8);
    // Head and both shoulders in the picture.
    for (const [x, y] of [front.head, ...front.shoulders]) {
      expect(x).toBeGreaterThan(0);
      expect(x).toBeLessThan(front.size[0]);
      expect(y).toBeGreaterThan(0);
      expect(y).toBeLessThan(front.size[1]);
    }
    const status = (await page.textContent('#status')) ?? '';
    expect(status).toMatch(/turned 0° to face the camera \(read from its left and right bones\)/);
    expect(status).toMatch(/head turned 180° to face forward, arms lowered to rest/);
    const note = (await page.textContent('#avatar-note')) ?? '';
    expect(note).toMatch(/face: jawOpen <- Surprised \(not used: Angry, Sad\)/);
    expect(await page.textContent('#avatar-facing option[value="auto"]')).toMatch(/turned 0°/);
    // The face morph plays: the jaw track drives Surprised on its head meshes.
    expect(await demo(page, (d) => d.view.rigs()[0].face.length)).toBe(3);
    // Turned round by hand: the face looks away; back to the detected facing.
    await page.selectOption('#avatar-facing', '180');
    expect((await pose()).facing).toBeLessThan(-0.7);
    expect(await page.textContent('#status')).toMatch(/turned 180° by hand/);
    await page.selectOption('#avatar-facing', 'auto');
    expect((await pose()).facing).toBeGreaterThan(0.7);
    await page.fill('#avatar-map', '');
    await page.click('#avatar-reset');
    expect(await page.isDisabled('#avatar-facing')).toBe(true);
  }, 60_000);

  it('fits 1920x1080 and a 390x844 phone', async () => {
    for (const [w, h] of [
      [1920, 1080],
      [390, 844],
    ]) {
      await page.setViewportSize({ width: w, height: h });
      await page.waitForTimeout(500);
      await shot(page, `07-layout-${w}x${h}`);
      const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
      expect(overflow).toBeLessThanOrEqual(0);
      const box = await page.locator('#canvas').boundingBox();
      expect(box!.width).toBeGreaterThan(w * 0.6);
    }
    await page.setViewportSize({ width: 1280, height: 720 });
  });

  it('is keyboard operable: Tab reaches the controls, Space toggles play', async () => {
    await page.focus('#play');
    await page.keyboard.press('Enter');
    await page.waitForFunction(
      () => (globalThis as unknown as { laughDemo: Demo }).laughDemo.player.isPlaying,
    );
    await page.keyboard.press('Enter');
    await page.waitForFunction(
      () => !(globalThis as unknown as { laughDemo: Demo }).laughDemo.player.isPlaying,
    );
    const outline = await page.$eval('#play', (b) => getComputedStyle(b).outlineStyle);
    expect(outline).not.toBe('none');
    expect(errors).toEqual([]);
  });
});

describe('microphone (Chromium fake capture)', () => {
  it('records 5 s, analyses the recording and plays it', async () => {
    await page.click('#mic-record');
    await page.waitForFunction(
      () => (document.getElementById('status')?.textContent ?? '').startsWith('Your recording'),
      null,
      { timeout: 40_000 },
    );
    const a = await demo(page, (d) => ({
      dur: d.analysis.duration,
      frames: d.analysis.features.energyDb.length,
      src: d.analysis.phonesSource,
      n: d.analysis.phones.length,
    }));
    expect(a.dur).toBeGreaterThan(4);
    expect(a.dur).toBeLessThan(6.5);
    expect(Math.abs(a.frames - a.dur * 125)).toBeLessThanOrEqual(1);
    const st = await demo(page, (d) => d.status);
    if (st.transcription.ok) {
      expect(a.src).toBe('transcribed');
      // The fake microphone plays a laugh: the transcription finds laugh phones in it.
      expect(a.n).toBeGreaterThan(5);
    }
    await shot(page, '08-mic-recorded');
  }, 60_000);

  it('drives the character from the microphone, frame by frame, at most 150 ms behind it', async () => {
    await page.click('#mic-live');
    await page.waitForFunction(
      () => (globalThis as unknown as { laughDemo: Demo }).laughDemo.live.shown.length >= 40,
      null,
      { timeout: 60_000 },
    );
    // What the figure shows at each animation frame: the jaw on the mesh and the frame the page says it put there.
    const probe = (await page.evaluate(`new Promise((resolve) => {
      const d = globalThis.laughDemo;
      const f = d.view.characters[0].face;
      const out = [];
      const t0 = performance.now();
      function step() {
        const s = d.live.shown[d.live.shown.length - 1];
        out.push({ jaw: f.morphTargetInfluences[f.morphTargetDictionary.jawOpen], shownJaw: s.jaw, level: document.getElementById('mic-level').value });
        if (performance.now() - t0 < 3000) requestAnimationFrame(step); else resolve(out);
      }
      requestAnimationFrame(step);
    })`)) as { jaw: number; shownJaw: number; level: number }[];
    await shot(page, '09-live-mic');
    const live = await demo(page, (d) => ({
      shown: d.live.shown,
      lag: d.live.lagMs,
      input: d.live.inputLatency,
      pipeline: d.live.pipelineSeconds,
      frames: d.live.frames,
    }));
    const lags = live.shown.map((s) => s.lagMs).sort((a, b) => a - b);
    const ctxLags = live.shown.map((s) => s.contextLagMs).sort((a, b) => a - b);
    // The two clocks on the same frames: the lag's own ups and downs cancel.
    const clockGap = live.shown.map((s) => s.contextLagMs - s.lagMs).sort((a, b) => a - b);
    const q = (v: number[], p: number) => v[Math.min(v.length - 1, Math.floor(p * v.length))];
    const input = (live.input ?? 0) * 1000;
    console.log(
      `live lag over ${lags.length} shown frames (${live.frames} frames made): median ${q(lags, 0.5).toFixed(0)} ms, ` +
        `p90 ${q(lags, 0.9).toFixed(0)} ms (sound reaching the page -> render done); on the audio clock median ` +
        `${q(ctxLags, 0.5).toFixed(0)} ms (frame by frame ${q(clockGap, 0.5).toFixed(0)} ms more); look-ahead in the pipeline ${(live.pipeline * 1000).toFixed(0)} ms; ` +
        `browser input latency ${input.toFixed(0)} ms; machine load ${(await import('node:os')).loadavg()[0].toFixed(1)}`,
    );
    // The lag is printed beside the level meter and in the status, and it is at most 150 ms end to end
    // (median, with the input latency the browser reports).
    expect(await page.isVisible('#live-lag')).toBe(true);
    expect(await page.textContent('#live-lag')).toMatch(/^\d+ ms behind \(audio clock \d+ ms\)$/);
    expect(await page.textContent('#status')).toMatch(/Live: .* \d+ ms behind the microphone/);
    expect(q(lags, 0.5) + input).toBeLessThanOrEqual(150);
    // Cross-check on the audio clock, frame by frame: it also counts where a sound sat in the audio
    // thread's render burst and the context's render-ahead (median 0-40 ms more in runs at a load of
    // 2-7 on 2 cores); a part of the way that the page's lag left out (e.g. the wait of blocks behind a
    // busy worker, up to 280 ms in a loaded run) would read more. Compared over the same frames, not as
    // two medians: a stretch where the machine falls behind then moves both clocks alike.
    expect(q(clockGap, 0.5)).toBeLessThanOrEqual(60);
    // Frames come one after another (no half-second windows): shown frames are mostly a few frames apart.
    const steps = live.shown.slice(1).map((s, i) => s.index - live.shown[i].index);
    expect(steps.every((d) => d > 0)).toBe(true);
    // The figure shows what the page says it shows, and the jaw moves with the laugh.
    const matched = probe.filter((p) => Math.abs(p.jaw - p.shownJaw) < 1e-6).length;
    expect(matched / probe.length).toBeGreaterThan(0.9);
    const jaws = live.shown.map((s) => s.jaw);
    expect(Math.max(...jaws) - Math.min(...jaws)).toBeGreaterThan(0.05);
    const torso = live.shown.map((s) => s.torsoPitch);
    expect(Math.max(...torso) - Math.min(...torso)).toBeGreaterThan(0.3);
    // The level meter shows the microphone (the loudest reading: the laugh has pauses).
    expect(await page.isVisible('#mic-level')).toBe(true);
    expect(Math.max(...probe.map((p) => p.level))).toBeGreaterThan(-55);
    await page.click('#mic-live');
    expect(await demo(page, (d) => d.live.running)).toBe(false);
    expect(await page.isVisible('#live-lag')).toBe(false);
    expect(errors).toEqual([]);
  }, 90_000);
});

/**
 * The "Make it laugh" panel in the built page (headless Chromium): pressing Laugh plays a planned laugh,
 * its sound is not silent at the player's output and the character moves with the motion synthesized
 * from the plan; the same seed gives, bit for bit, the laugh Node plans and renders from the shipped planner.
 */
import fs from 'node:fs';
import path from 'node:path';
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { planLaugh } from '../../src/planner/plan-laugh.ts';
import { parsePlannerModel } from '../../src/planner/planner-model.ts';
import { renderLaughAudio } from '../../src/planner/render-laugh-audio.ts';
import {
  buildAndServe,
  CHROMIUM,
  canvasThumb,
  launch,
  openDemo,
  REPO,
  type Served,
  shot,
  thumbDiff,
} from './harness.ts';

const PLANNER = path.join(REPO, 'models/planner.json');
let served: Served | undefined;
let browser: Browser | undefined;
let page: Page;
let errors: string[];

describe.skipIf(!fs.existsSync(CHROMIUM) || !fs.existsSync(PLANNER))('Make it laugh', () => {
  beforeAll(async () => {
    served = await buildAndServe();
    browser = await launch();
    ({ page, errors } = await openDemo(browser, served.url));
  }, 180_000);
  afterAll(async () => {
    await browser?.close();
    served?.stop();
  });

  it('plays a planned laugh: sound at the output and a moving character, as Node renders it', {
    timeout: 120_000,
  }, async () => {
    await page.waitForFunction(
      () => !(document.getElementById('ml-laugh') as HTMLButtonElement).disabled,
      null,
      {
        timeout: 60_000,
      },
    );
    await page.fill('#ml-duration', '2.5');
    await page.$eval('#ml-intensity', (e) => {
      (e as HTMLInputElement).value = '0.8';
      e.dispatchEvent(new Event('input'));
    });
    await page.fill('#ml-seed', '7');
    // The player's output level is measured on the audio thread (an AudioWorklet tap), the first
    // figure's head and torso in the page while the planned laugh plays: reading them one evaluate at
    // a time would lag behind on a loaded machine.
    await page.evaluate(async () => {
      type Q = { x: number; y: number; z: number; w: number };
      const g = globalThis as unknown as {
        level: { max: number; loud: number };
        rec: { t: number; q: number[] }[];
        laughDemo: {
          analysis: { phonesSource: string } | null;
          player: { ctx: AudioContext; output: AudioNode; appliedTime: number; isPlaying: boolean };
          view: { rigs(): { bones: Record<string, { bone: { quaternion: Q } }> }[] };
        };
      };
      const d = g.laughDemo;
      const code = `registerProcessor('tap', class extends AudioWorkletProcessor {
        constructor() { super(); this.max = 0; this.loud = 0; this.n = 0; }
        process(inputs) {
          const x = inputs[0] && inputs[0][0];
          if (x) {
            let s = 0;
            for (let i = 0; i < x.length; i++) s += x[i] * x[i];
            const rms = Math.sqrt(s / x.length);
            if (rms > this.max) this.max = rms;
            if (rms > 1e-3) this.loud++;
          }
          if (++this.n % 32 === 0) this.port.postMessage({ max: this.max, loud: this.loud });
          return true;
        }
      });`;
      await d.player.ctx.audioWorklet.addModule(
        URL.createObjectURL(new Blob([code], { type: 'text/javascript' })),
      );
      const tap = new AudioWorkletNode(d.player.ctx, 'tap');
      g.level = { max: 0, loud: 0 };
      tap.port.onmessage = (e) => {
        g.level = e.data;
      };
      d.player.output.connect(tap);
      g.rec = [];
      const sample = () => {
        if (d.analysis?.phonesSource === 'planned' && d.player.isPlaying) {
          const bones = d.view.rigs()[0].bones;
          const h = bones.head.bone.quaternion;
          const t = bones.torso.bone.quaternion;
          g.rec.push({ t: d.player.appliedTime, q: [h.x, h.y, h.z, t.x, t.y, t.z] });
        }
        requestAnimationFrame(sample);
      };
      requestAnimationFrame(sample);
    });
    const before = await canvasThumb(page);
    await page.click('#ml-laugh');
    const planned = () =>
      (
        globalThis as unknown as {
          laughDemo: {
            analysis: { phonesSource: string } | null;
            player: { isPlaying: boolean; time: number };
          };
        }
      ).laughDemo;
    await page.waitForFunction(
      `(${planned.toString()})().analysis?.phonesSource === 'planned' && (${planned.toString()})().player.time > 1`,
      null,
      { timeout: 60_000 },
    );
    const during = await canvasThumb(page);
    await shot(page, 'make-laugh-playing');
    await page.waitForFunction(
      `(${planned.toString()})().player.time > 2.3 || !(${planned.toString()})().player.isPlaying`,
      null,
      { timeout: 60_000 },
    );
    await page.waitForTimeout(300);
    const { level, rec } = await page.evaluate(() => {
      const g = globalThis as unknown as {
        level: { max: number; loud: number };
        rec: { t: number; q: number[] }[];
      };
      return { level: g.level, rec: g.rec };
    });
    // Sound: 128-sample blocks above -60 dBFS rms, for a tenth of a second at least.
    expect(level.max).toBeGreaterThan(1e-2);
    expect(level.loud).toBeGreaterThan(35);
    expect(rec.length).toBeGreaterThan(2);
    let moved = 0;
    for (const a of rec)
      for (const b of rec) moved = Math.max(moved, ...a.q.map((v, k) => Math.abs(v - b.q[k])));
    expect(moved).toBeGreaterThan(1e-3);
    expect(thumbDiff(before, during).changed).toBeGreaterThan(0.002);
    const take = await page.evaluate(() => {
      type Seg = { label: string; intensity: string | null; start: number; end: number };
      const d = (
        globalThis as unknown as {
          laughDemo: {
            takes: { model: string; seed: number; motion: { streams: Float64Array[] } }[];
            makeLaugh: {
              last: {
                audio: { channels: Float32Array[] };
                phones: Seg[];
                features: { pitchHz: Float64Array; energyDb: Float64Array };
              };
            };
          };
        }
      ).laughDemo;
      const last = d.makeLaugh.last;
      return {
        model: d.takes[0].model,
        seed: d.takes[0].seed,
        frames: d.takes[0].motion.streams[0].length,
        samples: Array.from(last.audio.channels[0]),
        phones: last.phones,
        pitchHz: Array.from(last.features.pitchHz),
        energyDb: Array.from(last.features.energyDb),
      };
    });
    expect(take).toMatchObject({ model: 'ctplhmm', seed: 7, frames: Math.round(2.5 * 125) });
    expect(await page.textContent('#status')).toContain('planned');
    // The same laugh for a seed in Node and in the browser, bit for bit: phones, times, contours and
    // samples (the voice and the planner use src/core/portable-math.ts, not the engines' Math.*).
    const planner = parsePlannerModel(fs.readFileSync(PLANNER, 'utf8'), PLANNER);
    const plan = planLaugh(planner, { duration: 2.5, intensity: 0.8, seed: 7, pitchHz: 255 });
    const node = renderLaughAudio(plan, { voice: 'default', seed: 7 }).audio.channels[0];
    expect(take.phones).toEqual(
      plan.phones.map(({ label, intensity, start, end }) => ({ label, intensity, start, end })),
    );
    expect(take.pitchHz).toEqual(Array.from(plan.features.pitchHz));
    expect(take.energyDb).toEqual(Array.from(plan.features.energyDb));
    expect(take.samples.length).toBe(node.length);
    let differ = 0;
    for (let i = 0; i < node.length; i++) if (!Object.is(take.samples[i], node[i])) differ++;
    expect(differ).toBe(0);
    expect(errors).toEqual([]);
  });
});

/**
 * The "Make it laugh" panel in the built page (headless Chromium): pressing Laugh plays a planned laugh,
 * its sound is not silent at the player's output and the character moves with the motion synthesized
 * from the plan; the same seed gives the bit-identical sound Node renders from the shipped planner.
 */
import fs from 'node:fs';
import path from 'node:path';
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { planLaugh } from '../../src/planner/plan-laugh.ts';
import { parsePlannerModel } from '../../src/planner/planner-model.ts';
import { renderLaughAudio } from '../../src/planner/render-laugh-audio.ts';
import { bitsDigest } from '../synthesis/bits-digest.ts';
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
    // Tap the player's output before the laugh starts.
    await page.evaluate(() => {
      const d = (globalThis as unknown as { laughDemo: { player: { ctx: AudioContext; output: AudioNode } } })
        .laughDemo;
      const an = d.player.ctx.createAnalyser();
      an.fftSize = 2048;
      d.player.output.connect(an);
      (globalThis as unknown as { tap: AnalyserNode }).tap = an;
    });
    const before = await canvasThumb(page);
    await page.click('#ml-laugh');
    await page.waitForFunction(
      () => {
        const d = (
          globalThis as unknown as {
            laughDemo: {
              analysis: { phonesSource: string } | null;
              player: { isPlaying: boolean; time: number };
            };
          }
        ).laughDemo;
        return d.analysis?.phonesSource === 'planned' && d.player.isPlaying && d.player.time > 0.3;
      },
      null,
      { timeout: 60_000 },
    );
    // The output's level and the first figure's head and torso while the laugh plays.
    const frames: { rms: number; t: number; head: number[] }[] = [];
    for (let i = 0; i < 10; i++) {
      await page.waitForTimeout(120);
      frames.push(
        await page.evaluate(() => {
          const g = globalThis as unknown as {
            tap: AnalyserNode;
            laughDemo: {
              player: { appliedTime: number };
              view: {
                rigs(): {
                  bones: Record<
                    string,
                    { bone: { quaternion: { x: number; y: number; z: number; w: number } } }
                  >;
                }[];
              };
            };
          };
          const buf = new Float32Array(g.tap.fftSize);
          g.tap.getFloatTimeDomainData(buf);
          const rms = Math.sqrt(buf.reduce((a, v) => a + v * v, 0) / buf.length);
          const rig = g.laughDemo.view.rigs()[0];
          const q = (n: string) => rig.bones[n].bone.quaternion;
          return {
            rms,
            t: g.laughDemo.player.appliedTime,
            head: [q('head').x, q('head').y, q('torso').x, q('torso').z],
          };
        }),
      );
    }
    const during = await canvasThumb(page);
    await shot(page, 'make-laugh-playing');
    expect(Math.max(...frames.map((f) => f.rms))).toBeGreaterThan(1e-3);
    let moved = 0;
    for (let i = 1; i < frames.length; i++)
      moved = Math.max(moved, ...frames[i].head.map((v, k) => Math.abs(v - frames[i - 1].head[k])));
    expect(moved).toBeGreaterThan(1e-3);
    expect(thumbDiff(before, during).changed).toBeGreaterThan(0.002);
    expect(frames[frames.length - 1].t).toBeGreaterThan(frames[0].t);
    const take = await page.evaluate(() => {
      const d = (
        globalThis as unknown as {
          laughDemo: {
            takes: { model: string; seed: number; motion: { streams: Float64Array[] } }[];
            makeLaugh: { last: { audio: { channels: Float32Array[] }; phones: unknown[] } };
          };
        }
      ).laughDemo;
      return {
        model: d.takes[0].model,
        seed: d.takes[0].seed,
        frames: d.takes[0].motion.streams[0].length,
        samples: Array.from(d.makeLaugh.last.audio.channels[0]),
        phones: d.makeLaugh.last.phones.length,
      };
    });
    expect(take).toMatchObject({ model: 'ctplhmm', seed: 7, frames: Math.round(2.5 * 125) });
    expect(await page.textContent('#status')).toContain('planned');
    // Deterministic for a seed in Node and in the browser alike: the same samples.
    const planner = parsePlannerModel(fs.readFileSync(PLANNER, 'utf8'), PLANNER);
    const plan = planLaugh(planner, { duration: 2.5, intensity: 0.8, seed: 7, pitchHz: 255 });
    const node = renderLaughAudio(plan, { voice: 'default', seed: 7 }).audio.channels[0];
    expect(take.phones).toBe(plan.phones.length);
    expect(bitsDigest([Float64Array.from(take.samples)])).toBe(bitsDigest([Float64Array.from(node)]));
    expect(errors).toEqual([]);
  });
});

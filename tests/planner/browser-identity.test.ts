/**
 * A planned laugh is the same bytes in Node and in the page: headless Chromium (skipped without
 * /usr/bin/chromium) runs laugh() on the shipped planner and bundle for a seed at two intensities, and
 * the bit digests of its phones (labels and times), pitch and energy contours, 44.1 kHz samples, motion
 * and face must be Node's; so must the portable math functions' digests (src/core/portable-math.ts),
 * whose Math.* counterparts Chromium and Node round differently in the last bit.
 */
import { existsSync, readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { describe, expect, it } from 'vitest';
import { parseBundle } from '../../src/models/bundle.ts';
import { parsePlannerModel } from '../../src/planner/planner-model.ts';
import { portableMathDigests } from '../core/portable-math-grid.ts';
import { CHROMIUM, REPO } from '../e2e/harness.ts';
import { readyTestPage } from '../e2e/ready-test-page.ts';
import { type LaughConfig, type LaughDigests, laughDigests } from './laugh-digests.ts';

const BUNDLE = resolve(REPO, 'models/default.json');
const PLANNER = resolve(REPO, 'models/planner.json');

describe.skipIf(!existsSync(CHROMIUM) || !existsSync(BUNDLE) || !existsSync(PLANNER))(
  'planned laugh in Chromium',
  () => {
    const testPage = readyTestPage(resolve(import.meta.dirname, 'browser-page'));

    it('gives bit for bit the Node laugh for a seed, and the same portable math', {
      timeout: 120_000,
    }, async () => {
      const configs: LaughConfig[] = [
        { duration: 2, intensity: 0.15, seed: 11 },
        { duration: 2, intensity: 0.85, seed: 11, voice: 'high' },
      ];
      const bundle = parseBundle(readFileSync(BUNDLE, 'utf8'), BUNDLE);
      const planner = parsePlannerModel(readFileSync(PLANNER, 'utf8'), PLANNER);
      const want = configs.map((c) => laughDigests(bundle, planner, c));
      const page = await testPage.open();
      type Api = {
        digests: (b: string, p: string, c: LaughConfig[]) => Promise<LaughDigests[]>;
        mathDigests: (n: number) => Record<string, string>;
      };
      const got = await page.evaluate(
        ([b, p, c]) => (window as unknown as { plannedLaugh: Api }).plannedLaugh.digests(b, p, c),
        [`/@fs${BUNDLE}`, `/@fs${PLANNER}`, configs] as const,
      );
      const math = await page.evaluate(
        (n) => (window as unknown as { plannedLaugh: Api }).plannedLaugh.mathDigests(n),
        2000,
      );
      expect(math).toEqual(portableMathDigests(2000));
      // The two laughs differ (the digests are not of empty parts).
      expect(want[0].audio).not.toBe(want[1].audio);
      expect(want[0].phones).not.toBe(want[1].phones);
      expect(got).toEqual(want);
    });
  },
);

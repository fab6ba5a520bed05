/**
 * Same seed => the same animation in Node and in the browser: the page (headless Chromium, skipped when
 * /usr/bin/chromium is absent) loads models/default.json, synthesizes the same input for the 3 model types,
 * both output modes, with and without features, and its bit digests of the streams and state paths must
 * equal Node's. (Chromium runs V8 like Node; other engines may round Math.exp / Math.log2 differently in
 * the last bit, which changes a draw only when a uniform falls within ~1e-16 of a boundary.)
 */
import { existsSync, readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { describe, expect, it } from 'vitest';
import { parseBundle } from '../../src/models/bundle.ts';
import { synthesizeDetailed } from '../../src/synthesis/synthesize.ts';
import { CHROMIUM } from '../e2e/harness.ts';
import { readyTestPage } from '../e2e/ready-test-page.ts';
import { bitsDigest } from './bits-digest.ts';
import { randomInput } from './inputs.ts';

const REPO = resolve(import.meta.dirname, '../..');
const BUNDLE = resolve(REPO, 'models/default.json');

describe.skipIf(!existsSync(CHROMIUM) || !existsSync(BUNDLE))('synthesis in Chromium', () => {
  const testPage = readyTestPage(resolve(import.meta.dirname, 'browser-page'));

  it('gives bit for bit the Node output for a seed', { timeout: 120_000 }, async () => {
    const { phones, features } = randomInput(30, 77);
    const configs = (['lhmm', 'tplhmm', 'ctplhmm'] as const).flatMap((model) =>
      (['means', 'smooth'] as const).flatMap((output) =>
        [true, false].map((withFeatures) => ({ model, output, seed: 5, withFeatures })),
      ),
    );
    const bundle = parseBundle(readFileSync(BUNDLE, 'utf8'), BUNDLE);
    const want = configs.map((c) => {
      const d = synthesizeDetailed(
        bundle,
        { phones, features: c.withFeatures ? features : undefined },
        { model: c.model, seed: c.seed, output: c.output },
      );
      return bitsDigest([...d.streams, ...d.states]);
    });
    const page = await testPage.open();
    const input = { phones, pitchHz: Array.from(features.pitchHz), energyDb: Array.from(features.energyDb) };
    const got = await page.evaluate(
      ([url, inp, cfg]) =>
        (
          window as unknown as { runSynthesis: (u: string, i: unknown, c: unknown) => Promise<string[]> }
        ).runSynthesis(url, inp, cfg),
      [`/@fs${BUNDLE}`, input, configs] as const,
    );
    // The configs really differ, except LHMM with and without features (LHMM ignores them).
    expect(new Set(want).size).toBe(configs.length - 2);
    expect(got).toEqual(want);
    // The page drew with the WebAssembly kernels (Node too: tests/models/sampler-kernels.test.ts).
    expect(await page.evaluate(() => (window as unknown as { kernels: boolean }).kernels)).toBe(true);
  });
});

/**
 * The features AudioWorklet in headless Chromium (skipped when /usr/bin/chromium is absent):
 * - in an OfflineAudioContext at the file's rate it must give exactly the Node streaming analyser's
 *   frames for the same samples;
 * - with Chromium's fake microphone playing a laugh-like file it must stream 125 frames per second,
 *   voiced where the file is, with the arrival delay measured in the page.
 */
import { LAUGH_PITCH_RANGE } from '../../src/analysis/laugh-pitch-range.ts';
import { existsSync, mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { type Browser, chromium } from 'playwright-core';
import type { ViteDevServer } from 'vite';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { praatPitch } from '../../src/analysis/praat-pitch.ts';
import { StreamingAnalyser } from '../../src/analysis/streaming.ts';
import { decodeWav } from '../../src/formats/wav.ts';
import { BASE_ARGS, CHROMIUM, devServerFor } from '../e2e/harness.ts';
import { FIXTURE_DIR } from './praat-fixtures.ts';
import { median } from './signals.ts';

const have = existsSync(CHROMIUM);
const WAV = join(FIXTURE_DIR, 'speech_48k.wav');

describe.skipIf(!have)('live features worklet in Chromium', () => {
  let server: ViteDevServer;
  let base = '';
  let browser: Browser | undefined;
  beforeAll(async () => {
    ({ server, base } = await devServerFor(resolve(import.meta.dirname, 'live-page'), {
      worker: { format: 'es' },
    }));
  });
  afterAll(async () => {
    await browser?.close();
    await server?.close();
  });

  async function page(extraArgs: string[] = []) {
    browser = await chromium.launch({
      executablePath: CHROMIUM,
      headless: true,
      args: [...BASE_ARGS, ...extraArgs],
    });
    const p = await browser.newPage();
    await p.goto(`${base}/index.html`);
    await p.waitForFunction(() => document.title === 'ready', null, { timeout: 30_000 });
    return p;
  }

  it('renders offline like the Node streaming analyser (F0 to 1e-6, dB to 1e-3)', async () => {
    const p = await page();
    const url = `/@fs${WAV}`;
    const got = (await p.evaluate(
      ([u, fs]) =>
        (window as unknown as { runOffline: (u: string, f: number) => Promise<unknown> }).runOffline(u, fs),
      [url, 48000] as const,
    )) as { frames: number[][]; samples: number };
    await browser?.close();
    browser = undefined;
    const x = decodeWav(readFileSync(WAV), WAV).channels[0];
    expect(got.samples).toBe(x.length);
    const s = new StreamingAnalyser(48000);
    const ref = [];
    for (let i = 0; i < x.length; i += 128) ref.push(...s.push(x.subarray(i, i + 128)));
    // Frames final before the end of the samples do not depend on what follows them.
    expect(got.frames.length).toBeGreaterThanOrEqual(ref.length);
    // Chromium's offline rendering from an AudioBufferSourceNode scales the samples by about
    // 1 + 1.5e-5 (the decoded buffer itself is exact: int16 / 32768), which shows as a constant
    // +1.3e-4 dB here; pitch is scale-invariant, so F0 and voicing must agree to rounding.
    let maxDb = 0;
    let maxRel = 0;
    for (let k = 0; k < ref.length; k++) {
      expect(got.frames[k][0]).toBe(ref[k].index);
      expect(got.frames[k][2] > 0).toBe(ref[k].f0 > 0);
      if (ref[k].f0 > 0) maxRel = Math.max(maxRel, Math.abs(got.frames[k][2] - ref[k].f0) / ref[k].f0);
      maxDb = Math.max(maxDb, Math.abs(got.frames[k][4] - ref[k].db));
    }
    console.log(
      `worklet vs Node on ${ref.length} frames: max F0 rel diff ${maxRel.toExponential(2)}, max dB diff ${maxDb.toExponential(2)}`,
    );
    expect(maxRel).toBeLessThan(1e-6);
    expect(maxDb).toBeLessThan(1e-3);
  }, 90_000);

  it('streams a fake microphone at 125 fps and reports the arrival delay', async () => {
    const dir = mkdtempSync(join(tmpdir(), 'laughmotion-mic-'));
    const wav = join(dir, 'mic.wav');
    writeFileSync(wav, readFileSync(WAV));
    const p = await page([
      '--use-fake-device-for-media-stream',
      '--use-fake-ui-for-media-stream',
      `--use-file-for-fake-audio-capture=${wav}`,
    ]);
    const seconds = 3;
    const got = (await p.evaluate(
      (sec) => (window as unknown as { runMic: (s: number) => Promise<unknown> }).runMic(sec),
      seconds,
    )) as {
      frames: number[][];
      delays: number[];
      workletDelays: number[];
      sampleRate: number;
      latency: number;
    };
    const n = got.frames.length;
    // 125 frames per second of capture (start-up and the look-ahead cost a few frames).
    expect(n).toBeGreaterThan(125 * (seconds - 0.8));
    expect(n).toBeLessThan(125 * (seconds + 0.2));
    for (const [k, f] of got.frames.entries()) expect(f[0]).toBe(k);
    const f0 = got.frames.map((f) => f[2]).filter((f) => f > 0);
    // The file (Praat synthesizer speech, ~100 Hz male voice) is voiced in ~60% of its frames.
    const ref = praatPitch(
      Float64Array.from(decodeWav(readFileSync(WAV), WAV).channels[0]),
      48000,
      LAUGH_PITCH_RANGE,
    );
    const refMedian = median(Array.from(ref.f0).filter((f) => f > 0));
    expect(f0.length).toBeGreaterThan(0.2 * n);
    expect(Math.abs(median(f0) - refMedian) / refMedian).toBeLessThan(0.05);
    const w = [...got.workletDelays].sort((a, b) => a - b);
    const wMax = w[w.length - 1];
    const d = [...got.delays].sort((a, b) => a - b);
    const p50 = d[Math.floor(d.length / 2)];
    const p95 = d[Math.floor(d.length * 0.95)];
    console.log(
      `live worklet in Chromium: ${n} frames in ${seconds} s at ${got.sampleRate} Hz; stated latency ` +
        `${(got.latency * 1000).toFixed(1)} ms; arrival after the sound (AudioContext clock): median ` +
        `${(p50 * 1000).toFixed(1)} ms, 95th percentile ${(p95 * 1000).toFixed(1)} ms; final in the worklet ` +
        `${(w[0] * 1000).toFixed(1)}-${(wMax * 1000).toFixed(1)} ms after the sound`,
    );
    // In the worklet, values are final within the stated latency plus one 128-sample quantum.
    expect(wMax).toBeLessThanOrEqual(got.latency + 128 / got.sampleRate + 1e-6);
    expect(w[0]).toBeGreaterThanOrEqual(got.latency - 2 / got.sampleRate);
    expect(p50).toBeGreaterThanOrEqual(got.latency - 0.003);
  }, 90_000);
});

/**
 * Transcription speed in the page: 60 s of real laughter (the 48 kHz justforlaughs recording from
 * ../shared/real-laughs, repeated, as transcription.bench.ts) transcribed in headless Chromium by the
 * library's transcribe path with the shipped model and the demo's onnxruntime-web loader (CPU WASM,
 * one thread), pitch and energy given (the demo's worker analyses them first, for the motion too).
 * Median of several runs after a warm-up run, beside the 200 ms aim; the parts timed alone.
 */
import os from 'node:os';
import path from 'node:path';
import { launch, REPO } from '../e2e/harness.ts';
import type { PageRuns } from './transcription-page/page.ts';
import type { Bench } from './bench-api.ts';
import { buildAndServeTranscriptionPage } from './transcription-page.ts';

const WAV = path.join(REPO, '../shared/real-laughs/korymath_justforlaughs__example_audio.wav');
const AIM_MS = 200;

const bench: Bench = async ({ quick }) => {
  const seconds = quick ? 20 : 60;
  const runs = quick ? 3 : 7;
  const served = await buildAndServeTranscriptionPage(WAV);
  const browser = await launch();
  let r: PageRuns;
  try {
    const page = await browser.newPage();
    await page.goto(served.url);
    await page.waitForFunction(() => 'transcriptionBench' in globalThis);
    r = (await page.evaluate(
      ([wav, s, n]) =>
        (
          globalThis as unknown as {
            transcriptionBench: (w: string, s: number, n: number) => Promise<PageRuns>;
          }
        ).transcriptionBench(wav as string, s as number, n as number),
      [served.wavUrl, seconds, runs] as const,
    )) as PageRuns;
  } finally {
    await browser.close();
    await served.stop();
  }
  const sorted = [...r.transcribe].sort((a, b) => a - b);
  const median = sorted[sorted.length >> 1];
  const note = `${seconds} s of ${r.sampleRate / 1000} kHz real laughter (repeated), ${r.segments} phones; runs ${r.transcribe.map((v) => v.toFixed(0)).join(', ')} ms; headless Chromium, main thread, ORT wasm 1 thread (crossOriginIsolated ${r.crossOriginIsolated}), log-mel ${r.kernel ? 'WebAssembly kernel' : 'JS fallback'}; machine load average ${os.loadavg()[0].toFixed(1)}`;
  const scaled = (ms: number) => (ms * 60) / seconds;
  return [
    {
      id: 'browser.transcription.60s.ms',
      label: `Page: transcribe ${seconds} s, pitch and energy given (median of ${runs}; aim <= ${AIM_MS} ms for 60 s)`,
      value: median,
      unit: 'ms',
      better: 'lower',
      baseline: { label: 'aim for 60 s', value: (AIM_MS * seconds) / 60 },
      note,
    },
    {
      id: 'browser.transcription.front_end.ms',
      label: 'Page part: log-mel + base features (per 60 s)',
      value: scaled(r.frontEnd),
      unit: 'ms',
      better: 'lower',
    },
    {
      id: 'browser.transcription.onnx.ms',
      label: 'Page part: ONNX frame classifier on every frame (per 60 s)',
      value: scaled(r.classifier),
      unit: 'ms',
      better: 'lower',
    },
    {
      id: 'browser.transcription.decode.ms',
      label: 'Page part: duration-aware Viterbi (per 60 s)',
      value: scaled(r.decode),
      unit: 'ms',
      better: 'lower',
    },
    {
      id: 'browser.transcription.pitch_energy.ms',
      label: 'Page, for context: pitch and energy analysis of the same audio (per 60 s; not in the aim)',
      value: scaled(r.pitchEnergy),
      unit: 'ms',
      better: 'lower',
    },
  ];
};
export default bench;

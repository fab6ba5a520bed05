/**
 * The transcription bench page (tests/bench/transcription-page) built with Vite's API into a temp
 * folder, the real recording it transcribes copied beside it, served by `vite preview` with the
 * demo's cross-origin isolation headers. Shared by browser-transcription.bench.ts.
 */
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { build, preview } from 'vite';
import { freePort, REPO } from '../e2e/harness.ts';

const PAGE = path.join(REPO, 'tests/bench/transcription-page');
const COI = { 'Cross-Origin-Opener-Policy': 'same-origin', 'Cross-Origin-Embedder-Policy': 'require-corp' };

export interface ServedPage {
  url: string;
  /** URL of the copied recording, relative to the page. */
  wavUrl: string;
  stop(): Promise<void>;
}

export async function buildAndServeTranscriptionPage(wavPath: string): Promise<ServedPage> {
  const outDir = fs.mkdtempSync(path.join(os.tmpdir(), 'laughmotion-transcription-page-'));
  const shared = {
    configFile: false as const,
    root: PAGE,
    logLevel: 'error' as const,
    // As the demo's build: the bare onnxruntime-web import is Node's fallback (src/app/ort-not-bundled.ts).
    resolve: {
      alias: [{ find: /^onnxruntime-web$/, replacement: path.join(REPO, 'src/app/ort-not-bundled.ts') }],
    },
    build: { outDir, emptyOutDir: true, target: 'es2022' },
    worker: { format: 'es' as const },
  };
  await build(shared);
  fs.copyFileSync(wavPath, path.join(outDir, 'recording.wav'));
  const port = await freePort();
  const server = await preview({
    ...shared,
    preview: { port, strictPort: true, host: '127.0.0.1', headers: COI },
  });
  return {
    url: `http://127.0.0.1:${port}/`,
    wavUrl: 'recording.wav',
    async stop() {
      await new Promise<void>((resolve) => server.httpServer.close(() => resolve()));
      fs.rmSync(outDir, { recursive: true, force: true });
    },
  };
}

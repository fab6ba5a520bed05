/// <reference types="vitest/config" />
import { existsSync, readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { defineConfig, type HtmlTagDescriptor, type Plugin } from 'vite';

// Cross-origin isolation lets onnxruntime-web use threads (see ../shared/toolchain.md, item 3).
const coi = { 'Cross-Origin-Opener-Policy': 'same-origin', 'Cross-Origin-Embedder-Policy': 'require-corp' };

/**
 * The demo greets with the first sample: its sound, TextGrid and recorded motion are preloaded by the
 * HTML, so they arrive while the scripts load instead of after them (the page's fetches reuse them).
 */
function preloadGreeting(): Plugin {
  const index = resolve(import.meta.dirname, 'public/static/samples/index.json');
  return {
    name: 'laughmotion-preload-greeting',
    transformIndexHtml(html, ctx) {
      if (!ctx.filename.endsWith('index.html') || !existsSync(index)) return html;
      const first = (JSON.parse(readFileSync(index, 'utf8')) as { samples: Record<string, unknown>[] })
        .samples[0];
      if (!first) return html;
      const files = [first.motionCsv, first.textGrid, first.wav].filter(
        (f): f is string => typeof f === 'string',
      );
      const tags: HtmlTagDescriptor[] = files.map((href) => ({
        tag: 'link',
        attrs: { rel: 'preload', href, as: 'fetch', crossorigin: 'anonymous' },
        injectTo: 'head',
      }));
      return { html, tags };
    },
  };
}

export default defineConfig(({ command }) => ({
  root: 'public',
  plugins: [preloadGreeting()],
  // Page build only: the bare onnxruntime-web import is Node's fallback (see src/app/ort-not-bundled.ts).
  resolve:
    command === 'build'
      ? {
          alias: [
            {
              find: /^onnxruntime-web$/,
              replacement: resolve(import.meta.dirname, 'src/app/ort-not-bundled.ts'),
            },
          ],
        }
      : {},
  publicDir: 'static',
  build: {
    outDir: '../dist',
    emptyOutDir: true,
    target: 'es2022',
    // Four pages: the demo, the character viewer, the perceptual study and its admin page.
    rolldownOptions: {
      input: {
        index: resolve(import.meta.dirname, 'public/index.html'),
        character: resolve(import.meta.dirname, 'public/character.html'),
        study: resolve(import.meta.dirname, 'public/study.html'),
        admin: resolve(import.meta.dirname, 'public/admin.html'),
      },
    },
  },
  server: { headers: coi, fs: { allow: ['..'] } },
  preview: { headers: coi },
  worker: { format: 'es' },
  test: {
    root: '.',
    include: ['tests/**/*.test.ts'],
    exclude: ['node_modules/**', 'dist/**'],
    testTimeout: 60_000,
    hookTimeout: 120_000,
    pool: 'forks',
    // In CI also write a JSON report, from which .ci/run prints the plain 'N passed, N failed' line.
    reporters: process.env.CI ? ['default', ['json', { outputFile: 'reports/vitest.json' }]] : ['default'],
  },
}));

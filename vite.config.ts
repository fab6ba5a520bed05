/// <reference types="vitest/config" />
import { resolve } from 'node:path';
import { defineConfig } from 'vite';

// Cross-origin isolation lets onnxruntime-web use threads (see ../shared/toolchain.md, item 3).
const coi = { 'Cross-Origin-Opener-Policy': 'same-origin', 'Cross-Origin-Embedder-Policy': 'require-corp' };

export default defineConfig(({ command }) => ({
  root: 'public',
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

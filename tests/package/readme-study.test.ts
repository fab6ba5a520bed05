/** README's study-kit quick start, command by command, into a temporary folder. */
import { execSync } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { readmeBlock } from './readme.ts';

const REPO = path.resolve(import.meta.dirname, '../..');
const tmp = mkdtempSync(path.join(os.tmpdir(), 'laughmotion-readme-study-'));
afterAll(() => rmSync(tmp, { recursive: true, force: true }));

describe('README quick start: the study kit', () => {
  it('prepares, simulates and analyses a study', () => {
    const study = path.join(tmp, 'try');
    const reports = path.join(tmp, 'reports');
    const lines = readmeBlock('sh', 'npm run study -- prepare').trim().split('\n');
    expect(lines.length).toBe(3);
    for (const line of lines) {
      const cmd = line.replaceAll('study/try', study).replace(/--out reports\b/, `--out ${reports}`);
      execSync(cmd, { cwd: REPO, stdio: 'pipe' });
    }
    expect(existsSync(path.join(study, 'manifest.json'))).toBe(true);
    for (const ext of ['txt', 'json', 'svg', 'png'])
      expect(existsSync(path.join(reports, `study-try.${ext}`))).toBe(true);
  });
});

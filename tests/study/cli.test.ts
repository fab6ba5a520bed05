import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { analyzeStudy } from '../../src/study/analysis.ts';
import { studyFigureSpec } from '../../src/study/figure.ts';
import { vegaLiteToSvg } from '../../src/report/node/plot.ts';
import { makeManifest } from './fixture.ts';

const REPO = path.resolve(import.meta.dirname, '../..');
const tmp = mkdtempSync(path.join(os.tmpdir(), 'laughmotion-study-cli-'));
afterAll(() => rmSync(tmp, { recursive: true, force: true }));

const run = (...args: string[]) =>
  execFileSync(process.execPath, ['--import', 'tsx', path.join(REPO, 'src/cli/study.ts'), ...args], {
    cwd: REPO,
    encoding: 'utf8',
    stdio: ['ignore', 'pipe', 'pipe'],
  });

describe('npm run study: prepare -> simulate -> analyze -> export', () => {
  it('runs the whole dry run on the hand-made corpus', () => {
    const dir = path.join(tmp, 'cli-likert');
    const out = run(
      'prepare',
      '--corpus',
      'tests/fixtures/handmade-corpus',
      '--test-subject',
      's01',
      '--design',
      'likert',
      '--out',
      dir,
    );
    expect(out).toMatch(/likert study "cli-likert": 3 samples/);
    expect(run('simulate', '--study', dir, '--participants', '6')).toMatch(
      /simulated 6 participants \(72 answers\)/,
    );
    const reports = path.join(tmp, 'reports');
    const a = run('analyze', '--study', dir, '--out', reports);
    expect(a).toMatch(/6 SIMULATED participants/);
    expect(a).toMatch(/Welch/);
    for (const ext of ['txt', 'json', 'svg', 'png'])
      expect(existsSync(path.join(reports, `study-cli-likert.${ext}`))).toBe(true);
    expect(readFileSync(path.join(reports, 'study-cli-likert.svg'), 'utf8')).toContain(
      'SIMULATED participants',
    );
    run('export', '--study', dir, '--format', 'csv');
    expect(readFileSync(path.join(dir, 'export.csv'), 'utf8').trim().split('\n')).toHaveLength(73);
    // Bad options are named.
    expect(() => run('simulate', '--study', dir, '--participants', 'many')).toThrow(
      /--participants: expected an integer/,
    );
  });
});

describe('study figures', () => {
  it('render for both designs, and say when participants were simulated', async () => {
    const m = makeManifest('pairwise', 2);
    const rows = [0, 1, 2].map((p) => ({
      participant: p,
      sampleId: 'sample1',
      question: 'naturalness' as const,
      condition: 'ctplhmm' as const,
      value: null,
    }));
    const real = await vegaLiteToSvg(
      studyFigureSpec(analyzeStudy(m, rows, { total: 3, finished: 3, simulated: 0 }), m),
    );
    expect(real).toContain('3 participants');
    expect(real).not.toContain('SIMULATED');
    expect(real).toContain('paper (interval only)');
    const sim = await vegaLiteToSvg(
      studyFigureSpec(analyzeStudy(m, rows, { total: 3, finished: 3, simulated: 2 }), m),
    );
    expect(sim).toContain('SIMULATED participants (2 of 3');
    const lk = makeManifest('likert', 2);
    const lrows = [1, 2, 3, 4, 5, 4].flatMap((v, p) => [
      {
        participant: p,
        sampleId: 'sample1',
        question: 'naturalness' as const,
        condition: 'ctplhmm' as const,
        value: v,
      },
      {
        participant: p,
        sampleId: 'sample2',
        question: 'naturalness' as const,
        condition: 'human' as const,
        value: 5 - (v % 2),
      },
    ]);
    const svg = await vegaLiteToSvg(
      studyFigureSpec(analyzeStudy(lk, lrows, { total: 6, finished: 6, simulated: 6 }), lk),
    );
    expect(svg).toContain('SIMULATED participants');
    expect(svg).toContain('mean rating');
  });
});

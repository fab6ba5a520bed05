import { spawnSync } from 'node:child_process';
import { mkdtempSync, mkdirSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';

const root = path.resolve(import.meta.dirname, '../..');
const tmp = mkdtempSync(path.join(os.tmpdir(), 'laughmotion-eval-cli-'));
afterAll(() => rmSync(tmp, { recursive: true, force: true }));

function run(args: string[]) {
  return spawnSync(process.execPath, ['--import', 'tsx', path.join(root, 'src/cli/evaluate.ts'), ...args], {
    cwd: root,
    encoding: 'utf8',
    timeout: 60_000,
  });
}

describe('npm run evaluate: bad input fails clearly', () => {
  it('names the episode and the missing motion file', () => {
    const dir = path.join(tmp, 'corpus');
    mkdirSync(path.join(dir, 's3'), { recursive: true });
    writeFileSync(path.join(dir, 's3', 'ep1.wav'), 'RIFF');
    writeFileSync(path.join(dir, 's3', 'ep1.TextGrid'), '');
    const r = run(['--corpus', dir, '--test-subject', 's3', '--bundle', path.join(tmp, 'none.json')]);
    expect(r.status).toBe(1);
    expect(r.stderr).toContain('s3/ep1 lacks .motion.csv or .bvh');
  });
  it('names a missing test subject', () => {
    const dir = path.join(tmp, 'corpus2');
    mkdirSync(path.join(dir, 's1'), { recursive: true });
    const r = run(['--corpus', dir, '--test-subject', 's9', '--bundle', 'x.json']);
    expect(r.status).toBe(1);
    expect(r.stderr).toContain('subject folders s9');
    // In a pooled list, the one that is missing is named.
    const pooled = run(['--corpus', dir, '--test-subject', 's1,s9', '--bundle', 'x.json']);
    expect(pooled.status).toBe(1);
    expect(pooled.stderr).toContain('subject folders s9');
    expect(pooled.stderr).not.toContain('folders s1');
  });
  it('rejects bad quick-check and pass-through options with usage', () => {
    const base = ['--corpus', tmp, '--test-subject', 's3', '--bundle', 'x.json'];
    const r = run([...base, '--motion-only', '--episodes', '0']);
    expect(r.status).toBe(2);
    expect(r.stderr).toContain('--episodes must be a positive integer');
    const s = run([...base, '--synthesis-options', '{"seed":3}']);
    expect(s.status).toBe(2);
    expect(s.stderr).toContain('"seed" is set by the evaluation');
    const b = run([...base, '--baselines', 'oracle']);
    expect(b.status).toBe(2);
    expect(b.stderr).toContain('--baselines: "oracle" is not one of training, test');
  });
  it('rejects a missing required argument with usage', () => {
    const r = run(['--corpus', tmp]);
    expect(r.status).toBe(2);
    expect(r.stderr).toContain('--test-subject is required');
  });
});

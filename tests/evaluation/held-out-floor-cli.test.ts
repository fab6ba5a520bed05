import { spawnSync } from 'node:child_process';
import { mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';

const root = path.resolve(import.meta.dirname, '../..');
const tmp = mkdtempSync(path.join(os.tmpdir(), 'laughmotion-floor-cli-'));
afterAll(() => rmSync(tmp, { recursive: true, force: true }));

const run = (args: string[]) =>
  spawnSync(process.execPath, ['--import', 'tsx', path.join(root, 'src/cli/held-out-floor.ts'), ...args], {
    cwd: root,
    encoding: 'utf8',
    timeout: 60_000,
  });

describe('npm run report:held-out-floor: only a corpus of this simulator', () => {
  it("refuses another generator's corpus, naming the file and both generators", () => {
    const dir = path.join(tmp, 'other');
    mkdirSync(path.join(dir, 's3'), { recursive: true });
    writeFileSync(
      path.join(dir, 'corpus.json'),
      JSON.stringify({ generator: { name: 'mocap-lab', version: '1' } }),
    );
    const r = run(['--corpus', dir]);
    expect(r.status).toBe(2);
    expect(r.stderr).toContain(path.join(dir, 'corpus.json'));
    expect(r.stderr).toContain('laughmotion-laugh-simulator');
    expect(r.stderr).toContain('mocap-lab 1');
  });
  it('refuses a corpus without corpus.json', () => {
    const dir = path.join(tmp, 'bare');
    mkdirSync(dir, { recursive: true });
    const r = run(['--corpus', dir]);
    expect(r.status).toBe(2);
    expect(r.stderr).toContain('corpus.json');
  });
});

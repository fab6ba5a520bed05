/**
 * The journal's fsync through a kept-open descriptor (src/study/node/atomic-file.ts FileSyncer): it
 * follows the path to a replaced file, fails when the file is gone (the store then undoes and answers
 * 500), and closing while an fsync is in flight lets that fsync finish.
 */
import { mkdtempSync, renameSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { afterEach, describe, expect, it } from 'vitest';
import { FileSyncer } from '../../src/study/node/atomic-file.ts';

const dirs: string[] = [];
afterEach(() => {
  for (const d of dirs.splice(0)) rmSync(d, { recursive: true, force: true });
});

function file(): string {
  const dir = mkdtempSync(path.join(os.tmpdir(), 'lm-syncer-'));
  dirs.push(dir);
  const f = path.join(dir, 'journal.jsonl');
  writeFileSync(f, '{"seq":1}\n');
  return f;
}

describe('FileSyncer', () => {
  it('syncs, follows a replaced file, and fails when the file is gone', async () => {
    const f = file();
    const s = new FileSyncer(f);
    await s.sync();
    writeFileSync(`${f}.new`, '{"seq":2}\n');
    renameSync(`${f}.new`, f);
    await expect(s.sync()).resolves.toBeUndefined();
    rmSync(f);
    await expect(s.sync()).rejects.toThrow(/ENOENT/);
    s.close();
  });

  it('close while an fsync is in flight: that fsync resolves, later ones are refused', async () => {
    const f = file();
    const s = new FileSyncer(f);
    const inFlight = s.sync();
    s.close();
    await expect(inFlight).resolves.toBeUndefined();
    await expect(s.sync()).rejects.toThrow(/closed/);
  });
});

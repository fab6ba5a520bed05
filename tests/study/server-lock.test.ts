import { mkdtempSync, readFileSync, statSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { serverLock, studyPaths, takeLock } from '../../src/study/node/study-files.ts';

describe('study server lock', () => {
  it('stores the simulator credential owner-only, and a reader of another live server gets it back', () => {
    const dir = mkdtempSync(path.join(tmpdir(), 'lm-lock-'));
    const release = takeLock(dir, 'http://127.0.0.1:9', 'sim-secret');
    const p = studyPaths(dir).lock;
    expect(statSync(p).mode & 0o777).toBe(0o600);
    expect(JSON.parse(readFileSync(p, 'utf8'))).toMatchObject({
      pid: process.pid,
      simulatorToken: 'sim-secret',
    });
    // Its own lock is not "another server"; one held by a live other process (the parent) is.
    expect(serverLock(dir)).toBeNull();
    writeFileSync(
      p,
      JSON.stringify({ pid: process.ppid, url: 'http://127.0.0.1:9', simulatorToken: 'sim-secret' }),
    );
    expect(serverLock(dir)).toEqual({
      pid: process.ppid,
      url: 'http://127.0.0.1:9',
      simulatorToken: 'sim-secret',
    });
    release();
    expect(serverLock(dir)).toBeNull();
  });
});

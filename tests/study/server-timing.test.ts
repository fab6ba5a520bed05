/**
 * A server built with `timing` records each API request's time inside it and prints the distribution
 * at close, in the line the load bench reads back (parseServerTiming).
 */
import { rmSync } from 'node:fs';
import { afterEach, describe, expect, it, vi } from 'vitest';
import { buildStudyServer, parseServerTiming, serverTimingLine } from '../../src/study/node/server.ts';
import { openStudyStore } from '../../src/study/node/study-files.ts';
import { makeStudyDir } from './fixture.ts';

const dirs: string[] = [];
afterEach(() => {
  vi.restoreAllMocks();
  for (const d of dirs.splice(0)) rmSync(d, { recursive: true, force: true });
});

describe('server timing', () => {
  it('the line reads back as written (nearest-rank quantiles)', () => {
    const ms = Array.from({ length: 200 }, (_, i) => i + 1);
    expect(parseServerTiming(`x\n${serverTimingLine(ms)}\ny`)).toEqual({
      requests: 200,
      p50: 100,
      p99: 198,
      max: 200,
    });
    expect(parseServerTiming('no such line')).toBeNull();
  });

  it('counts the API requests a server with timing answered and prints them at close', async () => {
    const { dir, manifest } = makeStudyDir('pairwise', 2);
    dirs.push(dir);
    const store = await openStudyStore(dir, manifest);
    const app = await buildStudyServer({
      studyDir: dir,
      manifest,
      store,
      adminToken: 'a',
      pageDir: null,
      timing: true,
    });
    const written: string[] = [];
    vi.spyOn(process.stderr, 'write').mockImplementation((s) => {
      written.push(String(s));
      return true;
    });
    for (let i = 0; i < 3; i++) expect((await app.inject({ url: '/api/study' })).statusCode).toBe(200);
    const signUp = await app.inject({ method: 'POST', url: '/api/sessions', payload: { consent: true } });
    expect(signUp.statusCode).toBe(201);
    // Not an API request: not counted.
    await app.inject({ url: '/' });
    await app.close();
    store.close();
    const t = parseServerTiming(written.join(''));
    expect(t?.requests).toBe(4);
    expect(t?.p50).toBeGreaterThanOrEqual(0);
    expect(t?.max).toBeGreaterThanOrEqual(t?.p99 ?? Number.NaN);
  });
});

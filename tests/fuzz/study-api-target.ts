/**
 * Fuzz target `study-api`: damaged HTTP requests to the study server (fastify inject, the real routes,
 * store and rate limits; journal on /dev/shm when there is one). Seeds are valid requests of every
 * route, with live participant and admin tokens; the damage hits the JSON body (structure-aware), the
 * raw body, the path, a header or the method. For this target a 4xx is the FormatError (a rejection):
 * it must carry the JSON error body {error: the status' name, field, expected, message} and change
 * nothing stored. A 5xx, a body that shows a stack trace or a file path, a rejection that changed the
 * store, or an exception out of the server is a crash.
 */
import { mkdtempSync, rmSync } from 'node:fs';
import { STATUS_CODES } from 'node:http';
import os from 'node:os';
import path from 'node:path';
import type { FastifyInstance } from 'fastify';
import { FormatError } from '../../src/core/errors.ts';
import type { Rng } from '../../src/core/prng.ts';
import { buildStudyServer } from '../../src/study/node/server.ts';
import { StudyStore } from '../../src/study/node/storage.ts';
import { makeStudyDir } from '../study/fixture.ts';
import { mutateJson, mutateText } from './mutators.ts';
import type { FuzzInput, FuzzTarget } from './targets.ts';

interface Req {
  method: 'GET' | 'POST' | 'PUT' | 'DELETE' | 'PATCH' | 'OPTIONS' | 'HEAD';
  url: string;
  headers: Record<string, string>;
  body?: string;
  /** Index into the address pool (the per-IP limits apply). */
  ip: number;
}

const METHODS: Req['method'][] = ['GET', 'POST', 'PUT', 'DELETE', 'PATCH', 'OPTIONS', 'HEAD'];
const ADMIN = 'fuzz-admin-token-0123456789';
const LEAK = /\bat [^\n]*:\d+:\d+|\.ts:\d|node_modules|\/work\/|\/tmp\/|\/dev\/shm/;
const MAX_URL = 16 * 1024;

const asText = (x: string | Uint8Array) => (typeof x === 'string' ? x : new TextDecoder().decode(x));
/** What an HTTP parser lets through in a header value (Node refuses CR, LF, NUL and non-Latin-1). */
const headerSafe = (s: string) => s.replace(/[\r\n\0]|[^\t\x20-\xff]/g, '').slice(0, 8192);

export function studyApiTarget(): FuzzTarget {
  let app: FastifyInstance | null = null;
  let store: StudyStore | null = null;
  let dirs: string[] = [];
  const seeds: Req[] = [];
  const json = { 'content-type': 'application/json' };

  const prepare = async () => {
    if (app) return;
    const made = makeStudyDir('pairwise', 3);
    const data = mkdtempSync(path.join(os.platform() === 'linux' ? '/dev/shm' : os.tmpdir(), 'lm-fuzz-'));
    dirs = [made.dir, data];
    store = await StudyStore.open(path.join(data, 'responses.sqlite'), {
      journal: path.join(data, 'responses.journal.jsonl'),
      snapshotMs: 60_000,
      log: () => {},
    });
    app = await buildStudyServer({
      studyDir: made.dir,
      manifest: made.manifest,
      store,
      adminToken: ADMIN,
      pageDir: null,
      limits: {
        sessionsPerIp: { max: 50, windowMs: 60_000 },
        requestsPerIp: { max: 2000, windowMs: 60_000 },
        responsesPerToken: { max: 30, windowMs: 60_000 },
      },
    });
    const sessions = [];
    for (let i = 0; i < 3; i++) {
      const r = await app.inject({
        method: 'POST',
        url: '/api/sessions',
        headers: json,
        payload: JSON.stringify({ consent: true, age: 30 + i, gender: 'other' }),
        remoteAddress: '10.0.0.250',
      });
      sessions.push(
        JSON.parse(r.body) as {
          token: string;
          trials: { index: number; stimuli: { id: string }[] }[];
        },
      );
    }
    const bearer = (t: string) => ({ authorization: `Bearer ${t}` });
    seeds.push(
      { method: 'GET', url: '/api/study', headers: {}, ip: 0 },
      {
        method: 'POST',
        url: '/api/sessions',
        headers: json,
        body: JSON.stringify({ consent: true, age: 41, gender: 'female' }),
        ip: 0,
      },
      { method: 'GET', url: '/api/session', headers: bearer(sessions[0].token), ip: 0 },
      {
        method: 'POST',
        url: '/api/session/finish',
        headers: { ...json, ...bearer(sessions[2].token) },
        body: '{}',
        ip: 0,
      },
      { method: 'GET', url: '/api/admin/export?format=csv', headers: bearer(ADMIN), ip: 0 },
      { method: 'GET', url: '/api/admin/export?format=json', headers: bearer(ADMIN), ip: 0 },
      { method: 'GET', url: '/api/admin/summary', headers: bearer(ADMIN), ip: 0 },
      { method: 'GET', url: '/stimuli/sample1.wav', headers: {}, ip: 0 },
      { method: 'GET', url: '/stimuli/../manifest.json', headers: {}, ip: 0 },
      { method: 'GET', url: '/%61pi/admin/export', headers: bearer(ADMIN), ip: 0 },
    );
    for (const s of sessions.slice(0, 2))
      for (const t of s.trials) {
        const id = t.stimuli[0].id;
        seeds.push({
          method: 'POST',
          url: '/api/session/responses',
          headers: { ...json, ...bearer(s.token) },
          body: JSON.stringify({
            trial: t.index,
            stimuli: t.stimuli.map((x) => x.id),
            answers: { naturalness: id, synchronisation: id, intensity: id, interCorrelation: id },
            plays: 1,
            elapsedMs: 12_000,
          }),
          ip: 0,
        });
      }
  };

  const input = (rng: Rng): FuzzInput => {
    const seed = seeds[rng.int(seeds.length)];
    const q: Req = { ...seed, headers: { ...seed.headers }, ip: rng.int(64) };
    const k = rng.int(10);
    if (k < 5 && q.body !== undefined) q.body = asText(mutateJson(q.body, rng));
    else if (k < 7) q.url = asText(mutateText(q.url, rng)).slice(0, MAX_URL);
    else if (k < 8) {
      const names = Object.keys(q.headers);
      const name = names.length ? names[rng.int(names.length)] : 'authorization';
      const r = rng.int(3);
      if (r === 0) delete q.headers[name];
      else q.headers[name] = headerSafe(asText(mutateText(q.headers[name] ?? 'Bearer x', rng)));
      if (r === 2)
        q.headers['content-type'] = [
          'text/plain',
          'application/json; charset=latin1',
          '',
          'multipart/form-data',
        ][rng.int(4)];
    } else if (k < 9) q.method = METHODS[rng.int(METHODS.length)];
    else q.body = asText(mutateText(q.body ?? '{"consent":true}', rng));
    // What a request line can carry: no control characters or spaces (an HTTP parser refuses them
    // before the server sees the request), starting with "/".
    // biome-ignore lint/suspicious/noControlCharactersInRegex: these are the characters a request line refuses
    q.url = q.url.replace(/[\x00-\x20\x7f]/g, '');
    if (!q.url.startsWith('/')) q.url = `/${q.url}`;
    // inject parses the path as a WHATWG URL, which reads a leading "//" or "/\" as a host (a request
    // line does not): such a path gets a first segment, so doubled slashes are still sent.
    if (/^\/[/\\]/.test(q.url)) q.url = `/x${q.url}`;
    return JSON.stringify(q);
  };

  const run = async (x: FuzzInput) => {
    if (!app || !store) throw new Error('study-api: prepare() was not called');
    const q = JSON.parse(typeof x === 'string' ? x : asText(x)) as Req;
    const seq = store.lastSeq;
    const res = await app.inject({
      method: q.method,
      url: q.url,
      headers: q.headers,
      payload: q.method === 'GET' || q.method === 'HEAD' ? undefined : q.body,
      remoteAddress: `10.0.${q.ip >> 4}.${q.ip & 15}`,
    });
    const code = res.statusCode;
    const where = `${q.method} ${q.url.slice(0, 80)}`;
    if (code >= 500) throw new Error(`${where}: status ${code}: ${res.body.slice(0, 200)}`);
    if (LEAK.test(res.body))
      throw new Error(`${where}: the reply shows internals: ${res.body.slice(0, 200)}`);
    if (code < 400) return res.body.length;
    if (store.lastSeq !== seq) throw new Error(`${where}: rejected with ${code}, yet the store changed`);
    if (q.method !== 'HEAD') {
      let body: { error?: unknown; field?: unknown; expected?: unknown; message?: unknown };
      try {
        body = JSON.parse(res.body);
      } catch {
        throw new Error(`${where}: ${code} without a JSON error body: ${res.body.slice(0, 120)}`);
      }
      if (
        body.error !== STATUS_CODES[code] ||
        typeof body.field !== 'string' ||
        typeof body.expected !== 'string' ||
        typeof body.message !== 'string'
      )
        throw new Error(`${where}: ${code} with a malformed error body: ${res.body.slice(0, 200)}`);
    }
    // A rejection as the API promises it: counted as this target's FormatError.
    throw new FormatError('request', where, 'a request the study accepts', `${code}`);
  };

  return {
    name: 'study-api',
    fullN: 100_000,
    input,
    run,
    prepare,
    async dispose() {
      await app?.close();
      store?.close();
      app = null;
      store = null;
      for (const d of dirs) rmSync(d, { recursive: true, force: true });
    },
  };
}

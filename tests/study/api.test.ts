import { copyFileSync, existsSync, readFileSync, rmSync, statSync } from 'node:fs';
import path from 'node:path';
import type { FastifyInstance } from 'fastify';
import { afterEach, describe, expect, it } from 'vitest';
import { buildStudyServer, type RateLimits } from '../../src/study/node/server.ts';
import { injectCall, simulateParticipants } from '../../src/study/node/simulate.ts';
import { StudyStore } from '../../src/study/node/storage.ts';
import { openStudyStore, studyPaths } from '../../src/study/node/study-files.ts';
import type { Design, StudyManifest } from '../../src/study/manifest.ts';
import { makeStudyDir } from './fixture.ts';

const ADMIN = 'admin-token-for-tests';
const open: { app: FastifyInstance; store: StudyStore; dir: string }[] = [];

async function start(
  design: Design,
  opts: { dir?: string; manifest?: StudyManifest; limits?: Partial<RateLimits>; now?: () => number } = {},
) {
  const made = opts.dir ? { dir: opts.dir, manifest: opts.manifest! } : makeStudyDir(design, 3);
  const files = studyPaths(made.dir);
  const store = await openStudyStore(made.dir, made.manifest);
  const app = await buildStudyServer({
    studyDir: made.dir,
    manifest: made.manifest,
    store,
    adminToken: ADMIN,
    pageDir: null,
    now: opts.now,
    limits: {
      sessionsPerIp: { max: 1000, windowMs: 60_000 },
      requestsPerIp: { max: 100_000, windowMs: 60_000 },
      responsesPerToken: { max: 1000, windowMs: 60_000 },
      ...opts.limits,
    },
  });
  const ctx = { app, store, dir: made.dir, manifest: made.manifest, files };
  open.push(ctx);
  return ctx;
}

async function stop(ctx: { app: FastifyInstance; store: StudyStore }) {
  await ctx.app.close();
  ctx.store.close();
}

afterEach(async () => {
  for (const c of open.splice(0)) {
    await c.app.close().catch(() => {});
    try {
      c.store.close();
    } catch {
      // already closed
    }
    rmSync(c.dir, { recursive: true, force: true });
  }
});

// biome-ignore lint/suspicious/noExplicitAny: response bodies of many shapes, checked field by field
type Json = Record<string, any>;
async function req(
  app: FastifyInstance,
  method: 'GET' | 'POST',
  url: string,
  body?: unknown,
  token?: string,
  raw?: string,
) {
  const r = await app.inject({
    method,
    url,
    payload: raw ?? (body === undefined ? undefined : JSON.stringify(body)),
    headers: {
      ...(body !== undefined || raw !== undefined ? { 'content-type': 'application/json' } : {}),
      ...(token ? { authorization: `Bearer ${token}` } : {}),
    },
  });
  let json: Json = {};
  try {
    json = JSON.parse(r.body);
  } catch {
    json = { text: r.body };
  }
  return { status: r.statusCode, json, headers: r.headers };
}

async function session(app: FastifyInstance, body: unknown = { consent: true, age: 30, gender: 'female' }) {
  const r = await req(app, 'POST', '/api/sessions', body);
  expect(r.status).toBe(201);
  return r.json as {
    token: string;
    participant: number;
    trials: { index: number; sampleId: string; stimuli: { id: string }[] }[];
  };
}

function pairwiseAnswer(t: { index: number; stimuli: { id: string }[] }, pick = 0) {
  const id = t.stimuli[pick].id;
  return {
    trial: t.index,
    stimuli: t.stimuli.map((s) => s.id),
    answers: { naturalness: id, synchronisation: id, intensity: id, interCorrelation: id },
    plays: 1,
    elapsedMs: 12_000,
  };
}

describe('study API: happy path', () => {
  it('pairwise: session -> answers -> finish -> admin export (CSV and JSON)', async () => {
    const { app, store } = await start('pairwise');
    const info = await req(app, 'GET', '/api/study');
    expect(info.json).toMatchObject({ design: 'pairwise', trials: 3 });
    const s = await session(app);
    expect(s.trials).toHaveLength(3);
    expect(s.trials[0].stimuli).toHaveLength(2);
    for (const t of s.trials) {
      const r = await req(app, 'POST', '/api/session/responses', pairwiseAnswer(t), s.token);
      expect(r.status).toBe(201);
    }
    const f = await req(app, 'POST', '/api/session/finish', {}, s.token);
    expect(f.status).toBe(200);
    expect(f.json.completionCode).toMatch(/^[0-9A-F]{8}$/);
    const resume = await req(app, 'GET', '/api/session', undefined, s.token);
    expect(resume.json).toMatchObject({ finished: true, answered: [0, 1, 2] });
    expect(store.counts()).toEqual({ participants: 1, finished: 1, responses: 3, answers: 12 });
    const csv = await app.inject({
      method: 'GET',
      url: '/api/admin/export?format=csv',
      headers: { authorization: `Bearer ${ADMIN}` },
    });
    expect(csv.statusCode).toBe(200);
    const lines = csv.body.trim().split('\n');
    expect(lines[0]).toBe(
      'participant,simulated,age,gender,pattern,finished,trial,sampleId,shown,plays,elapsedMs,serverElapsedMs,tooFast,question,stimulusId,condition,value,answeredAt',
    );
    expect(lines).toHaveLength(13);
    expect(lines[1]).toMatch(/^1,false,30,female,0,true,0,sample\d,/);
    const json = await req(app, 'GET', '/api/admin/export?format=json', undefined, ADMIN);
    expect(json.json.answers).toHaveLength(12);
    // The stored token is a hash; the token itself is nowhere in the database file.
    expect(readFileSync(store.file).includes(Buffer.from(s.token))).toBe(false);
  });

  it('likert: integer ratings 1..5 on the one clip shown', async () => {
    const { app, store } = await start('likert');
    const s = await session(app, { consent: true });
    for (const t of s.trials) {
      const r = await req(
        app,
        'POST',
        '/api/session/responses',
        {
          trial: t.index,
          stimuli: [t.stimuli[0].id],
          answers: { naturalness: 1, synchronisation: 5, intensity: 3, interCorrelation: 4 },
          plays: 2,
          elapsedMs: 5000,
        },
        s.token,
      );
      expect(r.status).toBe(201);
    }
    expect(
      store
        .exportRows()
        .map((r) => r.value)
        .sort(),
    ).toEqual([1, 1, 1, 3, 3, 3, 4, 4, 4, 5, 5, 5]);
  });
});

describe('study API: hostile submissions get a 4xx naming the field and change nothing', () => {
  it('rejects each bad body with the field and what was expected', async () => {
    const { app, store } = await start('pairwise');
    const s = await session(app);
    const other = await session(app);
    const t = s.trials[0];
    const good = pairwiseAnswer(t);
    const rowsNow = () => JSON.stringify([store.counts(), store.exportRows()]);
    const snapshot = rowsNow();
    const mtime = statSync(store.file).mtimeMs;
    const cases: [string, () => Promise<{ status: number; json: Json }>, number, string | RegExp][] = [
      ['no token', () => req(app, 'POST', '/api/session/responses', good), 401, 'authorization'],
      [
        'foreign token',
        () => req(app, 'POST', '/api/session/responses', good, 'A'.repeat(43)),
        401,
        'authorization',
      ],
      [
        'admin token as participant',
        () => req(app, 'POST', '/api/session/responses', good, ADMIN),
        401,
        'authorization',
      ],
      [
        'malformed JSON',
        () => req(app, 'POST', '/api/session/responses', undefined, s.token, '{"trial": 0,'),
        400,
        'body',
      ],
      ['not an object', () => req(app, 'POST', '/api/session/responses', [1, 2], s.token), 400, 'body'],
      [
        'string trial',
        () => req(app, 'POST', '/api/session/responses', { ...good, trial: '0' }, s.token),
        400,
        'trial',
      ],
      [
        'non-integer trial',
        () => req(app, 'POST', '/api/session/responses', { ...good, trial: 0.5 }, s.token),
        400,
        'trial',
      ],
      [
        'trial out of range',
        () => req(app, 'POST', '/api/session/responses', { ...good, trial: 7 }, s.token),
        400,
        'trial',
      ],
      [
        'negative plays',
        () => req(app, 'POST', '/api/session/responses', { ...good, plays: -1 }, s.token),
        400,
        'plays',
      ],
      [
        'not watched (0 plays)',
        () => req(app, 'POST', '/api/session/responses', { ...good, plays: 0 }, s.token),
        400,
        'plays',
      ],
      [
        'NaN elapsed (null in JSON)',
        () => req(app, 'POST', '/api/session/responses', { ...good, elapsedMs: Number.NaN }, s.token),
        400,
        'elapsedMs',
      ],
      [
        'unknown field',
        () => req(app, 'POST', '/api/session/responses', { ...good, admin: true }, s.token),
        400,
        'admin',
      ],
      [
        'unknown question',
        () =>
          req(
            app,
            'POST',
            '/api/session/responses',
            { ...good, answers: { ...good.answers, beauty: t.stimuli[0].id } },
            s.token,
          ),
        400,
        'answers.beauty',
      ],
      [
        'missing answer',
        () =>
          req(
            app,
            'POST',
            '/api/session/responses',
            { ...good, answers: { naturalness: t.stimuli[0].id } },
            s.token,
          ),
        400,
        'answers.synchronisation',
      ],
      [
        "stimulus of another participant's trial",
        () =>
          req(
            app,
            'POST',
            '/api/session/responses',
            {
              ...good,
              stimuli: other.trials
                .find((x) => x.stimuli[0].id !== t.stimuli[0].id && x.stimuli[1].id !== t.stimuli[0].id)!
                .stimuli.map((x) => x.id),
            },
            s.token,
          ),
        400,
        'stimuli',
      ],
      [
        'unknown stimulus id',
        () =>
          req(
            app,
            'POST',
            '/api/session/responses',
            { ...good, stimuli: ['xdeadbeef', t.stimuli[1].id] },
            s.token,
          ),
        400,
        'stimuli[0]',
      ],
      [
        'swapped sides',
        () =>
          req(
            app,
            'POST',
            '/api/session/responses',
            { ...good, stimuli: [t.stimuli[1].id, t.stimuli[0].id] },
            s.token,
          ),
        400,
        'stimuli',
      ],
      [
        'answer not one of the pair',
        () =>
          req(
            app,
            'POST',
            '/api/session/responses',
            { ...good, answers: { ...good.answers, intensity: 'xdeadbeef' } },
            s.token,
          ),
        400,
        'answers.intensity',
      ],
      [
        'rating on a pairwise study',
        () =>
          req(
            app,
            'POST',
            '/api/session/responses',
            { ...good, answers: { ...good.answers, naturalness: 5 } },
            s.token,
          ),
        400,
        'answers.naturalness',
      ],
      [
        'injection in an answer',
        () =>
          req(
            app,
            'POST',
            '/api/session/responses',
            { ...good, answers: { ...good.answers, naturalness: "x'); DROP TABLE answers;--" } },
            s.token,
          ),
        400,
        'answers.naturalness',
      ],
      [
        'script in gender',
        () => req(app, 'POST', '/api/sessions', { consent: true, gender: '<script>alert(1)</script>' }),
        400,
        'gender',
      ],
      [
        'SQL in gender',
        () => req(app, 'POST', '/api/sessions', { consent: true, gender: "'; DROP TABLE participants;--" }),
        400,
        'gender',
      ],
      [
        'free-text field',
        () => req(app, 'POST', '/api/sessions', { consent: true, comment: 'hello' }),
        400,
        'comment',
      ],
      ['no consent', () => req(app, 'POST', '/api/sessions', { consent: false }), 400, 'consent'],
      ['string age', () => req(app, 'POST', '/api/sessions', { consent: true, age: '30' }), 400, 'age'],
      ['age out of range', () => req(app, 'POST', '/api/sessions', { consent: true, age: 400 }), 400, 'age'],
      ['finish before answering', () => req(app, 'POST', '/api/session/finish', {}, s.token), 409, 'trial'],
      [
        'finish with a body',
        () => req(app, 'POST', '/api/session/finish', { completionCode: 'FAKE' }, s.token),
        400,
        'completionCode',
      ],
      [
        'admin export without token',
        () => req(app, 'GET', '/api/admin/export?format=csv'),
        401,
        'authorization',
      ],
      [
        'admin export with participant token',
        () => req(app, 'GET', '/api/admin/export', undefined, s.token),
        401,
        'authorization',
      ],
      [
        'huge body',
        () =>
          req(
            app,
            'POST',
            '/api/session/responses',
            undefined,
            s.token,
            JSON.stringify({ ...good, pad: 'x'.repeat(40_000) }),
          ),
        413,
        'body',
      ],
    ];
    for (const [name, run, status, field] of cases) {
      const r = await run();
      expect(r.status, name).toBe(status);
      expect(r.json.field, name).toEqual(field);
      expect(typeof r.json.expected, name).toBe('string');
      expect(r.json.message, name).toContain('expected');
    }
    // Nothing changed: same rows, and the file was not rewritten.
    expect(rowsNow()).toBe(snapshot);
    expect(statSync(store.file).mtimeMs).toBe(mtime);
    expect(store.counts()).toMatchObject({ participants: 2, responses: 0 });
  });

  it('serves only the stimuli: no traversal, no manifest or database; odd bodies and finished sessions', async () => {
    const { app, store, manifest } = await start('pairwise');
    const ok = await app.inject({ method: 'GET', url: `/${manifest.samples[0].audio}` });
    expect(ok.statusCode).toBe(200);
    for (const url of [
      '/stimuli/../manifest.json',
      '/stimuli/%2e%2e/responses.sqlite',
      '/manifest.json',
      '/responses.sqlite',
      '/stimuli/..%2fmanifest.json',
    ]) {
      const r = await app.inject({ method: 'GET', url });
      expect(r.statusCode, url).toBeGreaterThanOrEqual(400);
      expect(r.body, url).not.toContain('laughmotion-study');
    }
    const s = await session(app);
    // Prototype pollution attempt: refused by the JSON parser, nothing stored.
    const proto = await req(
      app,
      'POST',
      '/api/session/responses',
      undefined,
      s.token,
      '{"__proto__":{"admin":true},"trial":0}',
    );
    expect(proto.status).toBe(400);
    const text = await app.inject({
      method: 'POST',
      url: '/api/sessions',
      payload: 'consent=true',
      headers: { 'content-type': 'text/plain' },
    });
    expect([400, 415]).toContain(text.statusCode);
    expect(JSON.parse(text.body).field).toBe('body');
    for (const t of s.trials) await req(app, 'POST', '/api/session/responses', pairwiseAnswer(t), s.token);
    expect((await req(app, 'POST', '/api/session/finish', {}, s.token)).status).toBe(200);
    // Finishing twice returns the same code; answering after the end is refused.
    const code = store.participants()[0].completionCode;
    expect((await req(app, 'POST', '/api/session/finish', {}, s.token)).json.completionCode).toBe(code);
    const late = await req(app, 'POST', '/api/session/responses', pairwiseAnswer(s.trials[0], 1), s.token);
    expect(late.status).toBe(409);
    expect(store.counts()).toMatchObject({ participants: 1, responses: 3, answers: 12 });
  });

  it('likert: out-of-range, non-integer and string ratings', async () => {
    const { app, store } = await start('likert');
    const s = await session(app, { consent: true });
    const t = s.trials[0];
    const body = (v: unknown) => ({
      trial: t.index,
      stimuli: [t.stimuli[0].id],
      answers: { naturalness: v, synchronisation: 3, intensity: 3, interCorrelation: 3 },
      plays: 1,
      elapsedMs: 1,
    });
    for (const v of [0, 6, 2.5, '3', null, -1, 1e308]) {
      const r = await req(app, 'POST', '/api/session/responses', body(v), s.token);
      expect(r.status, String(v)).toBe(400);
      expect(r.json.field).toBe('answers.naturalness');
    }
    expect(store.counts().responses).toBe(0);
  });

  it('duplicate submissions are idempotent; a changed answer is refused', async () => {
    const { app, store } = await start('pairwise');
    const s = await session(app);
    const body = pairwiseAnswer(s.trials[0]);
    expect((await req(app, 'POST', '/api/session/responses', body, s.token)).status).toBe(201);
    const again = await req(app, 'POST', '/api/session/responses', body, s.token);
    expect(again.status).toBe(200);
    expect(again.json).toMatchObject({ duplicate: true, saved: false });
    const changed = await req(app, 'POST', '/api/session/responses', pairwiseAnswer(s.trials[0], 1), s.token);
    expect(changed.status).toBe(409);
    expect(changed.json.field).toBe('trial');
    expect(store.counts()).toMatchObject({ responses: 1, answers: 4 });
    expect(store.exportRows().every((r) => r.stimulusId === body.answers.naturalness)).toBe(true);
  });

  it('rate limits: new sessions per IP, submissions per token, requests per IP (429 + Retry-After)', async () => {
    const { app, store } = await start('pairwise', {
      limits: {
        sessionsPerIp: { max: 3, windowMs: 60_000 },
        responsesPerToken: { max: 4, windowMs: 60_000 },
      },
    });
    for (let i = 0; i < 3; i++) await session(app);
    const over = await req(app, 'POST', '/api/sessions', { consent: true });
    expect(over.status).toBe(429);
    expect(over.json.field).toBe('rate');
    expect(Number(over.headers['retry-after'])).toBeGreaterThan(0);
    expect(store.counts().participants).toBe(3);
    const s = (await req(app, 'GET', '/api/admin/export?format=json', undefined, ADMIN)).json.participants[0];
    expect(s.participant).toBe(1);
    // Flood one token with (identical) submissions.
    const { app: app2 } = await start('pairwise', {
      limits: { responsesPerToken: { max: 4, windowMs: 60_000 } },
    });
    const p = await session(app2);
    const codes: number[] = [];
    for (let i = 0; i < 8; i++)
      codes.push(
        (await req(app2, 'POST', '/api/session/responses', pairwiseAnswer(p.trials[0]), p.token)).status,
      );
    expect(codes).toEqual([201, 200, 200, 200, 429, 429, 429, 429]);
    const { app: app3 } = await start('pairwise', {
      limits: { requestsPerIp: { max: 5, windowMs: 60_000 } },
    });
    const got: number[] = [];
    for (let i = 0; i < 7; i++) got.push((await req(app3, 'GET', '/api/study')).status);
    expect(got).toEqual([200, 200, 200, 200, 200, 429, 429]);
  });
});

describe('study API: paths, quotas and error bodies', () => {
  it('an encoded or doubled /api/ path is limited like /api/ and keeps Cache-Control: no-store', async () => {
    const { app } = await start('pairwise', { limits: { requestsPerIp: { max: 4, windowMs: 60_000 } } });
    const got: number[] = [];
    for (const url of [
      '/api/study',
      '/%61pi/study',
      '/%61%70%69/study',
      '/api/study',
      '/%61pi/study',
      '/api/study',
    ])
      got.push((await req(app, 'GET', url)).status);
    expect(got).toEqual([200, 200, 200, 200, 429, 429]);
    const { app: app2 } = await start('pairwise');
    const r = await req(app2, 'GET', '/%61pi/admin/export?format=json', undefined, ADMIN);
    expect(r.status).toBe(200);
    expect(r.headers['cache-control']).toBe('no-store');
  });

  it('rejected sign-ups and rejected submissions use no quota', async () => {
    const { app } = await start('pairwise', {
      limits: {
        sessionsPerIp: { max: 2, windowMs: 60_000 },
        responsesPerToken: { max: 2, windowMs: 60_000 },
      },
    });
    for (let i = 0; i < 5; i++)
      expect((await req(app, 'POST', '/api/sessions', { consent: false })).status).toBe(400);
    const s = await session(app);
    await session(app);
    expect((await req(app, 'POST', '/api/sessions', { consent: true })).status).toBe(429);
    const good = pairwiseAnswer(s.trials[0]);
    for (let i = 0; i < 5; i++)
      expect((await req(app, 'POST', '/api/session/responses', { ...good, plays: 0 }, s.token)).status).toBe(
        400,
      );
    const codes: number[] = [];
    for (let i = 0; i < 3; i++)
      codes.push((await req(app, 'POST', '/api/session/responses', good, s.token)).status);
    expect(codes).toEqual([201, 200, 429]);
  });

  it('only the simulator credential flags a session simulated', async () => {
    const { app, store } = await start('pairwise');
    const r = await req(app, 'POST', '/api/sessions', { consent: true, simulated: true });
    expect([r.status, r.json.error, r.json.field]).toEqual([403, 'Forbidden', 'simulated']);
    const wrong = await app.inject({
      method: 'POST',
      url: '/api/sessions',
      payload: JSON.stringify({ consent: true, simulated: true }),
      headers: { 'content-type': 'application/json', 'x-study-simulator': 'guess' },
    });
    expect(wrong.statusCode).toBe(403);
    expect(store.counts().participants).toBe(0);
    const ok = await injectCall(app)('POST', '/api/sessions', { consent: true, simulated: true });
    expect(ok.status).toBe(201);
    expect(store.participants()[0].simulated).toBe(true);
  });

  it('error bodies name the real status', async () => {
    const { app } = await start('pairwise');
    const s = await session(app);
    const big = await req(
      app,
      'POST',
      '/api/session/responses',
      undefined,
      s.token,
      JSON.stringify({ pad: 'x'.repeat(40_000) }),
    );
    expect([big.status, big.json.error]).toEqual([413, 'Payload Too Large']);
    const conflict = await req(app, 'POST', '/api/session/finish', undefined, s.token);
    expect([conflict.status, conflict.json.error]).toEqual([409, 'Conflict']);
    const denied = await req(app, 'GET', '/stimuli/.hidden');
    expect([denied.status, denied.json.error, denied.json.field]).toEqual([403, 'Forbidden', 'path']);
    const bad = await req(app, 'POST', '/api/sessions', { consent: false });
    expect([bad.status, bad.json.error]).toEqual([400, 'Bad Request']);
    // Unknown routes and undecodable paths get the same error body as every other rejection.
    const unknown = await req(app, 'GET', '/api/nothing-here');
    expect([unknown.status, unknown.json.error, unknown.json.field]).toEqual([404, 'Not Found', 'path']);
    const badEscape = await req(app, 'GET', '/api/%zz');
    expect([badEscape.status, badEscape.json.error, badEscape.json.field]).toEqual([
      400,
      'Bad Request',
      'path',
    ]);
    expect(typeof badEscape.json.expected).toBe('string');
  });
});

describe('study storage: persistence', () => {
  it('everything acknowledged survives a restart (file + journal)', async () => {
    const a = await start('pairwise');
    const s = await session(a.app);
    await req(a.app, 'POST', '/api/session/responses', pairwiseAnswer(s.trials[0]), s.token);
    await stop(a);
    const b = await start('pairwise', { dir: a.dir, manifest: a.manifest });
    expect(b.store.replayed).toBe(0);
    expect(b.store.counts()).toMatchObject({ participants: 1, responses: 1, answers: 4 });
    // The same token still works after the restart, and the next participant gets the next number.
    const resume = await req(b.app, 'GET', '/api/session', undefined, s.token);
    expect(resume.json.answered).toEqual([0]);
    expect((await session(b.app)).participant).toBe(2);
  });

  it('a crash between the journal append and the file rename loses nothing (journal replay)', async () => {
    const a = await start('pairwise');
    const s = await session(a.app);
    const old = path.join(a.dir, 'old.sqlite');
    a.store.persist();
    copyFileSync(a.store.file, old);
    await req(a.app, 'POST', '/api/session/responses', pairwiseAnswer(s.trials[0]), s.token);
    await stop(a);
    // As if the process died after the journal line but before the new file replaced the old one.
    copyFileSync(old, a.files.db);
    const b = await start('pairwise', { dir: a.dir, manifest: a.manifest });
    expect(b.store.replayed).toBe(1);
    expect(b.store.counts()).toMatchObject({ participants: 1, responses: 1 });
    // A torn last journal line (crash mid-append) is ignored.
    await stop(b);
    const j = readFileSync(a.files.journal, 'utf8');
    const { writeFileSync } = await import('node:fs');
    writeFileSync(a.files.journal, `${j}{"seq":99,"type":"resp`);
    const c = await start('pairwise', { dir: a.dir, manifest: a.manifest });
    expect(c.store.counts()).toMatchObject({ participants: 1, responses: 1 });
    // The torn line was cut off, so later events append cleanly and the journal replays again.
    expect(readFileSync(a.files.journal, 'utf8')).toBe(j);
    await req(c.app, 'POST', '/api/session/responses', pairwiseAnswer(s.trials[1]), s.token);
    await stop(c);
    copyFileSync(old, a.files.db);
    const d = await start('pairwise', { dir: a.dir, manifest: a.manifest });
    expect(d.store.replayed).toBe(2);
    expect(d.store.counts()).toMatchObject({ participants: 1, responses: 2 });
  });

  it('the database file is never half-written: SIGKILL during writes leaves a readable prefix', async () => {
    const { dir } = makeStudyDir('pairwise', 3);
    const db = path.join(dir, 'responses.sqlite');
    const { spawn } = await import('node:child_process');
    const child = spawn(
      process.execPath,
      ['--import', 'tsx', path.join(import.meta.dirname, 'write-loop.ts'), db],
      {
        stdio: ['ignore', 'pipe', 'inherit'],
      },
    );
    // Kill it while it is writing (after a few acknowledged transactions).
    let acked = 0;
    await new Promise<void>((resolve) => {
      child.stdout!.on('data', (d: Buffer) => {
        acked = Math.max(acked, ...String(d).trim().split('\n').map(Number));
        if (acked >= 25) {
          child.kill('SIGKILL');
          resolve();
        }
      });
    });
    await new Promise((r) => child.on('exit', r));
    const st = await StudyStore.open(db, { journal: null, readOnly: true });
    const n = st.counts().participants;
    // Everything acknowledged is there, and the file parsed (sql.js throws on a torn file).
    expect(n).toBeGreaterThanOrEqual(acked);
    st.close();
    expect(existsSync(db)).toBe(true);
    rmSync(dir, { recursive: true, force: true });
  });
});

describe('study storage: integrity', () => {
  it('refuses a database prepared for another manifest (re-prepared stimuli)', async () => {
    const a = await start('pairwise');
    await session(a.app);
    await stop(a);
    const changed = structuredClone(a.manifest);
    changed.samples[0].stimuli[0].id = 'xchanged';
    await expect(openStudyStore(a.dir, changed)).rejects.toThrow(/another version of the study's stimuli/);
    // The same manifest opens fine.
    const again = await openStudyStore(a.dir, a.manifest);
    expect(again.counts().participants).toBe(1);
    again.close();
  });

  it('flags answers given sooner (server clock) than the clip lasts', async () => {
    let clock = Date.parse('2026-12-13T13:00:00Z');
    const { app, store, manifest } = await start('pairwise', { now: () => clock });
    const s = await session(app);
    const dur = (i: number) => manifest.samples.find((x) => x.id === s.trials[i].sampleId)!.durationS * 1000;
    clock += 1000; // 1 s for a clip of 9-11 s: cannot have been watched
    await req(app, 'POST', '/api/session/responses', pairwiseAnswer(s.trials[0]), s.token);
    clock += dur(1) + 5000;
    await req(app, 'POST', '/api/session/responses', pairwiseAnswer(s.trials[1]), s.token);
    const rows = store.exportRows().filter((r) => r.question === 'naturalness');
    expect(rows.map((r) => [r.trial, r.serverElapsedMs, r.tooFast])).toEqual([
      [0, 1000, true],
      [1, dur(1) + 5000, false],
    ]);
  });
});

describe('dry run: simulated participants through the API', () => {
  it('likert: 40 simulated participants, clips balanced, flagged simulated', async () => {
    const { app, store, manifest } = await start('likert');
    const r = await simulateParticipants(manifest, injectCall(app), 40, 3);
    expect(r.finished).toBe(40);
    const rows = store.exportRows().filter((x) => x.question === 'naturalness');
    const perClip = new Map<string, number>();
    for (const x of rows) perClip.set(x.stimulusId, (perClip.get(x.stimulusId) ?? 0) + 1);
    expect([...perClip.values()]).toEqual(new Array(6).fill(20));
    expect(store.participants().every((p) => p.simulated)).toBe(true);
  });
});

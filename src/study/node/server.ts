/**
 * The study server (fastify 5): the built page (dist/study.html), the stimuli, and a JSON API.
 *   GET  /api/study                 public study info (design, questions, number of trials)
 *   POST /api/sessions              {consent: true, age?, gender?} -> 201 {token, participant, trials}
 *   GET  /api/session               (Bearer token) the assignment and what is answered (resume)
 *   POST /api/session/responses     (Bearer) {trial, stimuli, answers, plays, elapsedMs} -> 201, or 200 if identical repeat
 *   POST /api/session/finish        (Bearer) -> {completionCode}
 *   GET  /api/admin/export?format=csv|json   (Bearer admin token) one row per answer
 *   GET  /api/admin/summary         (Bearer admin) progress: participants, answers per condition and sample
 *   GET  /admin.html                the admin page (it asks for the admin token and calls the two above)
 * Every rejected request gets a 4xx JSON body {error, field, expected, found?, message} and changes nothing.
 */
import { createHash, randomBytes, timingSafeEqual } from 'node:crypto';
import { existsSync } from 'node:fs';
import { STATUS_CODES } from 'node:http';
import path from 'node:path';
import fastifyStatic from '@fastify/static';
import Fastify, { type FastifyInstance, type FastifyReply, type FastifyRequest } from 'fastify';
import type { z } from 'zod';
import { assign, choosePattern, patternCount } from '../assignment.ts';
import { designOf, type StudyManifest, stimulusIndex } from '../manifest.ts';
import { describeIssue } from '../../formats/zod-issue.ts';
import { adminSummary } from './admin-summary.ts';
import {
  type AdminSummary,
  type ClientTrial,
  createSessionBody,
  finishBody,
  responseBody,
  type StudyInfo,
} from '../api-schemas.ts';
import { type Limit, RateLimiter } from './rate-limit.ts';
import type { ExportRow, ParticipantRow, StudyStore } from './storage.ts';

export interface RateLimits {
  /** New sessions per IP. */
  sessionsPerIp: Limit;
  /** Any API request per IP. */
  requestsPerIp: Limit;
  /** Submissions per participant token. */
  responsesPerToken: Limit;
}

export const DEFAULT_LIMITS: RateLimits = {
  sessionsPerIp: { max: 20, windowMs: 10 * 60_000 },
  requestsPerIp: { max: 600, windowMs: 60_000 },
  responsesPerToken: { max: 30, windowMs: 60_000 },
};

export interface StudyServerOptions {
  studyDir: string;
  manifest: StudyManifest;
  store: StudyStore;
  adminToken: string;
  /**
   * The dry-run simulator's credential: a session may be flagged `simulated` only by a request that
   * sends it as header `X-Study-Simulator`. Default: a random one per server (simulatorTokenOf gives it
   * to the in-process simulator).
   */
  simulatorToken?: string;
  /** The built site (dist/): study.html and assets/. Null: API and stimuli only. */
  pageDir: string | null;
  limits?: RateLimits;
  /** Unfinished sessions stop counting towards Likert balance after this long. */
  activeMs?: number;
  bodyLimit?: number;
  /** Behind a reverse proxy: trust its X-Forwarded-For (fastify's trustProxy), so rate limits see clients. */
  trustProxy?: boolean | string;
  logger?: boolean;
  /**
   * Record how long each API request spends in the server (from its first hook to the reply written)
   * and print the distribution on stderr when the server closes (the load bench reads it: the server's
   * share of the latency, apart from the client's). Default: $STUDY_SERVER_TIMING === '1'.
   */
  timing?: boolean;
  now?: () => number;
}

export class ApiError extends Error {
  constructor(
    readonly statusCode: number,
    readonly field: string,
    readonly expected: string,
    readonly found?: string,
    readonly headers: Record<string, string> = {},
  ) {
    super(`${field}: expected ${expected}${found === undefined ? '' : `, found ${found}`}`);
  }
}

export const hashToken = (t: string): string => createHash('sha256').update(t).digest('hex');

const simulatorTokens = new WeakMap<FastifyInstance, string>();
/** The simulator credential of a server built here (for the in-process dry run). */
export const simulatorTokenOf = (app: FastifyInstance): string | undefined => simulatorTokens.get(app);
export const SIMULATOR_HEADER = 'x-study-simulator';

/**
 * The path a request is routed by: percent-decoded and with repeated slashes merged, as the router
 * sees it, so "/%61pi/..." or "//api/..." cannot slip past what applies to "/api/" (rate limits,
 * Cache-Control).
 */
export function normalizedPath(url: string): string {
  const raw = url.split('?')[0];
  let p = raw;
  try {
    p = decodeURIComponent(raw);
  } catch {
    // A malformed escape is not decoded; the router answers 400 or 404 for it.
  }
  return p.replace(/\/{2,}/g, '/');
}

function isApiRequest(req: FastifyRequest): boolean {
  const route = req.routeOptions?.url;
  return (
    (typeof route === 'string' && route.startsWith('/api/')) || normalizedPath(req.url).startsWith('/api/')
  );
}

/** The reason phrase of a status ("Forbidden", "Payload Too Large", ...) for error bodies. */
const statusName = (code: number): string => STATUS_CODES[code] ?? 'Error';
const TOKEN_RE = /^[A-Za-z0-9_-]{43}$/;

function parseBody<T extends z.ZodType>(schema: T, body: unknown): z.infer<T> {
  const r = schema.safeParse(body ?? null);
  if (r.success) return r.data;
  const { where, expected, found } = describeIssue(r.error, body);
  throw new ApiError(400, where === '(root)' ? 'body' : where, expected, found);
}

function csvCell(v: unknown): string {
  let s = v === null || v === undefined ? '' : String(v);
  // Spreadsheet formula injection: neutralise a leading = + - @ (ids never start with one).
  if (/^[=+\-@\t\r]/.test(s)) s = `'${s}`;
  return /[",\n\r]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
}

export const EXPORT_COLUMNS: (keyof ExportRow)[] = [
  'participant',
  'simulated',
  'age',
  'gender',
  'pattern',
  'finished',
  'trial',
  'sampleId',
  'shown',
  'plays',
  'elapsedMs',
  'serverElapsedMs',
  'tooFast',
  'question',
  'stimulusId',
  'condition',
  'value',
  'answeredAt',
];

export function exportCsv(rows: readonly ExportRow[]): string {
  return `${[EXPORT_COLUMNS.join(','), ...rows.map((r) => EXPORT_COLUMNS.map((c) => csvCell(r[c])).join(','))].join('\n')}\n`;
}

/** What the page needs for one trial (urls under /stimuli/; ids opaque). */
function clientTrials(m: StudyManifest, p: ParticipantRow): ClientTrial[] {
  const byId = new Map(m.samples.map((s) => [s.id, s]));
  return p.assignment.trials.map((t) => {
    const s = byId.get(t.sampleId)!;
    const shown = t.stimuli.map((id) => s.stimuli.find((x) => x.id === id)!);
    return {
      index: t.index,
      sampleId: s.id,
      durationS: s.durationS,
      // One sound per trial: a stimulus with its own sound (a source that makes sound) plays it.
      audio: `/${shown[0].audio ?? s.audio}`,
      face: `/${s.face}`,
      stimuli: shown.map((x) => ({ id: x.id, motion: `/${x.motion}` })),
    };
  });
}

export async function buildStudyServer(o: StudyServerOptions): Promise<FastifyInstance> {
  const m = o.manifest;
  const design = designOf(m);
  const limits = o.limits ?? DEFAULT_LIMITS;
  const now = o.now ?? Date.now;
  const activeMs = o.activeMs ?? 2 * 3600_000;
  const limiter = new RateLimiter();
  const stimuli = stimulusIndex(m);
  const samples = new Map(m.samples.map((s) => [s.id, s]));
  const qids = m.questions.map((q) => q.id);
  // A trial's answer schema, built once per stimulus order (keys come from the assignments, not clients).
  const answerSchemas = new Map<string, ReturnType<typeof design.answerSchema>>();
  const answerSchemaOf = (shown: readonly string[]) => {
    const key = shown.join('\n');
    let schema = answerSchemas.get(key);
    if (!schema) {
      schema = design.answerSchema(shown, m);
      answerSchemas.set(key, schema);
    }
    return schema;
  };
  const adminHash = Buffer.from(hashToken(o.adminToken), 'hex');
  const simulatorToken = o.simulatorToken ?? randomBytes(32).toString('base64url');
  const simulatorHash = Buffer.from(hashToken(simulatorToken), 'hex');
  const fromSimulator = (req: FastifyRequest): boolean => {
    const h = req.headers[SIMULATOR_HEADER];
    return typeof h === 'string' && timingSafeEqual(Buffer.from(hashToken(h), 'hex'), simulatorHash);
  };
  const app = Fastify({
    logger: o.logger ?? false,
    bodyLimit: o.bodyLimit ?? 16 * 1024,
    trustProxy: o.trustProxy ?? false,
    // A URL the router cannot decode (a bad %-escape) is refused before any route or hook: with the
    // API's error body too, and the path shown bounded.
    frameworkErrors: (err: Error & { code?: string }, req: FastifyRequest, reply: FastifyReply) => {
      const p = req.url.length > 80 ? `${req.url.slice(0, 80)}...` : req.url;
      const bad = err.code === 'FST_ERR_BAD_URL';
      const field = bad ? 'path' : 'request';
      const expected = bad ? 'a path with valid %-escapes' : 'a well-formed request';
      reply
        .code(400)
        .header('Cache-Control', 'no-store')
        .send({
          error: statusName(400),
          field,
          expected,
          found: p,
          message: `${field}: expected ${expected}, found ${p}`,
        });
    },
  });

  app.addHook('onSend', async (req, reply, payload) => {
    reply.header('X-Content-Type-Options', 'nosniff');
    reply.header('Referrer-Policy', 'no-referrer');
    reply.header('X-Frame-Options', 'DENY');
    reply.header(
      'Content-Security-Policy',
      "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data:; connect-src 'self'; media-src 'self' blob:; frame-ancestors 'none'",
    );
    if (isApiRequest(req)) reply.header('Cache-Control', 'no-store');
    // A reply leaves only once every change it may have seen is on disk: the journal lines of the
    // requests of the moment share one fsync (group commit). If it fails, those changes are undone
    // and the reply becomes a 500 (nothing was saved).
    await o.store.durable();
    return payload;
  });

  app.setErrorHandler((err: Error & { statusCode?: number; code?: string }, _req, reply) => {
    if (err instanceof ApiError) {
      for (const [k, v] of Object.entries(err.headers)) reply.header(k, v);
      return reply.code(err.statusCode).send({
        error: statusName(err.statusCode),
        field: err.field,
        expected: err.expected,
        ...(err.found === undefined ? {} : { found: err.found }),
        message: err.message,
      });
    }
    const code = err.statusCode && err.statusCode >= 400 && err.statusCode < 500 ? err.statusCode : 500;
    if (code === 500) app.log.error(err);
    const expected =
      err.code === 'FST_ERR_CTP_BODY_TOO_LARGE'
        ? `a body of at most ${o.bodyLimit ?? 16 * 1024} bytes`
        : err.code === 'FST_ERR_CTP_INVALID_MEDIA_TYPE'
          ? 'Content-Type: application/json'
          : err.code?.startsWith('FST_ERR_CTP')
            ? 'a JSON body'
            : code === 403 || code === 404
              ? 'a path this study serves'
              : 'a valid request';
    // Body errors name the body; the rest (a denied or unknown file, a malformed URL) name the path.
    const field = code === 500 ? '' : err.code?.startsWith('FST_ERR_CTP') ? 'body' : 'path';
    return reply.code(code).send({
      error: statusName(code),
      field,
      expected: code === 500 ? 'no server error' : expected,
      ...(code === 500 ? {} : { found: err.message }),
      message:
        code === 500
          ? 'internal error (nothing was saved)'
          : `${field}: expected ${expected}, found ${err.message}`,
    });
  });

  if (o.timing ?? process.env.STUDY_SERVER_TIMING === '1') {
    const ms: number[] = [];
    app.addHook('onResponse', async (req, reply) => {
      if (isApiRequest(req) && ms.length < 10_000_000) ms.push(reply.elapsedTime);
    });
    app.addHook('onClose', async () => {
      process.stderr.write(`${serverTimingLine(ms)}\n`);
    });
  }

  // An unknown route gets the API's error body like every other rejection (the path shown bounded).
  app.setNotFoundHandler(async (req) => {
    const p = normalizedPath(req.url);
    throw new ApiError(
      404,
      'path',
      'a path this study serves',
      `${req.method} ${p.length > 80 ? `${p.slice(0, 80)}...` : p}`,
    );
  });

  app.addHook('onRequest', async (req) => {
    if (!isApiRequest(req)) return;
    const wait = limiter.hit(`ip:${req.ip}`, limits.requestsPerIp, now());
    if (wait !== null)
      throw new ApiError(
        429,
        'rate',
        `at most ${limits.requestsPerIp.max} requests per ${limits.requestsPerIp.windowMs / 1000} s`,
        undefined,
        {
          'Retry-After': String(wait),
        },
      );
  });

  const participantOf = (req: FastifyRequest): ParticipantRow => {
    const h = req.headers.authorization;
    const token = typeof h === 'string' && h.startsWith('Bearer ') ? h.slice(7).trim() : null;
    if (!token || !TOKEN_RE.test(token))
      throw new ApiError(
        401,
        'authorization',
        'header "Authorization: Bearer <participant token from POST /api/sessions>"',
      );
    const p = o.store.participantByTokenHash(hashToken(token));
    if (!p)
      throw new ApiError(
        401,
        'authorization',
        'a participant token issued by this study',
        'an unknown token',
      );
    return p;
  };

  const requireAdmin = (req: FastifyRequest): void => {
    const h = req.headers.authorization;
    const token = typeof h === 'string' && h.startsWith('Bearer ') ? h.slice(7).trim() : '';
    const got = Buffer.from(hashToken(token), 'hex');
    if (!token || !timingSafeEqual(got, adminHash))
      throw new ApiError(
        401,
        'authorization',
        'header "Authorization: Bearer <admin token printed at server start>"',
      );
  };

  app.get(
    '/api/study',
    async (): Promise<StudyInfo> => ({
      name: m.name,
      design: m.design,
      renderer: design.renderer,
      intro: design.intro,
      watchTarget: design.watchTarget,
      stimuliPerTrial: design.stimuliPerTrial,
      trials: m.samples.length,
      questions: m.questions.map((q) => ({ id: q.id, short: q.short, text: q.text })),
      likert: m.likert,
      simulatedCorpus: m.simulatedCorpus,
    }),
  );

  app.post('/api/sessions', async (req, reply) => {
    // Checked first, counted only once the session exists: a rejected sign-up uses no quota.
    const wait = limiter.wait(`session-ip:${req.ip}`, limits.sessionsPerIp, now());
    if (wait !== null)
      throw new ApiError(
        429,
        'rate',
        `at most ${limits.sessionsPerIp.max} new sessions per ${limits.sessionsPerIp.windowMs / 60_000} min from one address`,
        undefined,
        {
          'Retry-After': String(wait),
        },
      );
    const body = parseBody(createSessionBody, req.body);
    // A participant flagged simulated is dropped by `analyze --real-only`: only the simulator may say so.
    if (body.simulated && !fromSimulator(req))
      throw new ApiError(
        403,
        'simulated',
        `absent or false (only the dry-run simulator, with header ${SIMULATOR_HEADER}, creates simulated sessions)`,
        'true',
      );
    const id = o.store.nextParticipantId();
    const pattern = choosePattern(o.store.patternCounts(patternCount(m), now(), activeMs));
    const assignment = assign(m, id, pattern);
    const token = randomBytes(32).toString('base64url');
    const row = {
      id,
      tokenHash: hashToken(token),
      pattern: assignment.pattern,
      assignment,
      createdAt: new Date(now()).toISOString(),
      age: body.age ?? null,
      gender: body.gender ?? null,
      simulated: body.simulated ?? false,
    };
    o.store.addParticipant(row);
    limiter.hit(`session-ip:${req.ip}`, limits.sessionsPerIp, now());
    const p = o.store.participantByTokenHash(row.tokenHash)!;
    return reply.code(201).send({ token, participant: id, design: m.design, trials: clientTrials(m, p) });
  });

  app.get('/api/session', async (req) => {
    const p = participantOf(req);
    return {
      participant: p.id,
      design: m.design,
      trials: clientTrials(m, p),
      answered: o.store.answeredTrials(p.id),
      finished: p.finishedAt !== null,
      completionCode: p.completionCode,
    };
  });

  app.post('/api/session/responses', async (req, reply: FastifyReply) => {
    const p = participantOf(req);
    // Counted only for submissions that are stored or acknowledged as repeats, not for rejected ones.
    const wait = limiter.wait(`token:${p.id}`, limits.responsesPerToken, now());
    if (wait !== null)
      throw new ApiError(
        429,
        'rate',
        `at most ${limits.responsesPerToken.max} submissions per minute`,
        undefined,
        {
          'Retry-After': String(wait),
        },
      );
    const b = parseBody(responseBody, req.body);
    if (p.finishedAt)
      throw new ApiError(409, 'trial', 'an unfinished session (this one is finished; answers are final)');
    const t = p.assignment.trials[b.trial];
    if (!t)
      throw new ApiError(400, 'trial', `a trial index 0..${p.assignment.trials.length - 1}`, String(b.trial));
    b.stimuli.forEach((id, i) => {
      if (!stimuli.has(id))
        throw new ApiError(400, `stimuli[${i}]`, 'a stimulus id of this study', JSON.stringify(id));
    });
    if (b.stimuli.length !== t.stimuli.length || b.stimuli.some((id, i) => id !== t.stimuli[i]))
      throw new ApiError(
        400,
        'stimuli',
        `the stimuli of your trial ${b.trial}, in the order shown: ${JSON.stringify(t.stimuli)}`,
        JSON.stringify(b.stimuli),
      );
    for (const k of Object.keys(b.answers))
      if (!qids.includes(k as never))
        throw new ApiError(
          400,
          `answers.${k}`,
          `only the questions ${qids.join(', ')}`,
          'an unknown question',
        );
    const sample = samples.get(t.sampleId)!;
    const shown = {
      sampleId: t.sampleId,
      stimuli: t.stimuli.map((id) => ({ id, condition: stimuli.get(id)!.condition })),
    };
    const answers = qids.map((q) => {
      const v = b.answers[q];
      if (v === undefined) throw new ApiError(400, `answers.${q}`, 'an answer to every question', 'nothing');
      const r = answerSchemaOf(t.stimuli).safeParse(v);
      if (!r.success)
        throw new ApiError(400, `answers.${q}`, describeIssue(r.error, v).expected, JSON.stringify(v));
      return { question: q, ...design.storeAnswer(r.data, shown) };
    });
    const prev = o.store.response(p.id, b.trial);
    if (prev) {
      // Compared as stored (the store gives back a value, or the stimulus id for a choice).
      const same =
        JSON.stringify(prev.stimuli) === JSON.stringify(b.stimuli) &&
        answers.every((a) => prev.answers[a.question] === (a.value ?? a.stimulusId));
      if (same) {
        limiter.hit(`token:${p.id}`, limits.responsesPerToken, now());
        return reply.code(200).send({ saved: false, duplicate: true, trial: b.trial });
      }
      throw new ApiError(
        409,
        'trial',
        `a trial not answered yet (trial ${b.trial} is saved; answers are final)`,
      );
    }
    o.store.saveResponse(
      {
        participant: p.id,
        trial: b.trial,
        sampleId: t.sampleId,
        stimuli: b.stimuli,
        plays: b.plays,
        elapsedMs: b.elapsedMs,
        serverElapsedMs: Math.max(0, Math.round(now() - Date.parse(o.store.lastActivity(p.id)))),
        durationMs: Math.round(sample.durationS * 1000),
        answers,
      },
      new Date(now()).toISOString(),
    );
    limiter.hit(`token:${p.id}`, limits.responsesPerToken, now());
    return reply
      .code(201)
      .send({ saved: true, trial: b.trial, answered: o.store.answeredTrials(p.id).length });
  });

  app.post('/api/session/finish', async (req) => {
    const p = participantOf(req);
    parseBody(finishBody, req.body);
    if (p.finishedAt) return { completionCode: p.completionCode, finished: true };
    const answered = new Set(o.store.answeredTrials(p.id));
    const missing = p.assignment.trials.map((t) => t.index).filter((i) => !answered.has(i));
    if (missing.length)
      throw new ApiError(
        409,
        'trial',
        'every trial answered before finishing',
        `trials ${missing.join(', ')} unanswered`,
      );
    const code = randomBytes(4).toString('hex').toUpperCase();
    o.store.finish(p.id, code, new Date(now()).toISOString());
    return { completionCode: code, finished: true };
  });

  app.get('/api/admin/export', async (req, reply) => {
    requireAdmin(req);
    const q = req.query as Record<string, unknown>;
    const format = q.format ?? 'json';
    if (format !== 'csv' && format !== 'json')
      throw new ApiError(400, 'format', '"csv" or "json"', JSON.stringify(format));
    const rows = o.store.exportRows();
    if (format === 'csv')
      return reply
        .type('text/csv; charset=utf-8')
        .header('Content-Disposition', `attachment; filename="${m.name}-answers.csv"`)
        .send(exportCsv(rows));
    return {
      study: m.name,
      design: m.design,
      conditions: m.conditions,
      participants: o.store.participants().map(publicParticipant),
      answers: rows,
    };
  });

  app.get('/api/admin/summary', async (req): Promise<AdminSummary> => {
    requireAdmin(req);
    return adminSummary(m, o.store);
  });

  await app.register(fastifyStatic, {
    root: path.resolve(o.studyDir, 'stimuli'),
    prefix: '/stimuli/',
    decorateReply: false,
    index: false,
    dotfiles: 'deny',
  });
  if (o.pageDir && existsSync(path.join(o.pageDir, 'study.html'))) {
    // Only the study page and its assets (the build also holds the demo, which is not this site).
    await app.register(fastifyStatic, {
      root: path.resolve(o.pageDir),
      index: 'study.html',
      dotfiles: 'deny',
      allowedPath: (p) => p === '/' || p === '/study.html' || p === '/admin.html' || p.startsWith('/assets/'),
    });
  } else {
    app.get('/', async (_req, reply) =>
      reply
        .type('text/plain')
        .send('The study page is not built: run `npm run build` (or npm run study:serve builds it).'),
    );
  }
  simulatorTokens.set(app, simulatorToken);
  return app;
}

const TIMING_PREFIX = 'study server timing:';

/** The line a server with `timing` prints at close: API requests and quantiles of their time inside. */
export function serverTimingLine(ms: readonly number[]): string {
  const s = [...ms].sort((a, b) => a - b);
  const q = (f: number) => s[Math.min(s.length - 1, Math.max(0, Math.ceil(f * s.length) - 1))] ?? Number.NaN;
  return `${TIMING_PREFIX} ${s.length} requests, p50 ${q(0.5).toFixed(2)} ms, p99 ${q(0.99).toFixed(2)} ms, max ${q(1).toFixed(2)} ms`;
}

/** serverTimingLine read back from a server's stderr (null when it printed none). */
export function parseServerTiming(
  stderr: string,
): { requests: number; p50: number; p99: number; max: number } | null {
  const m = new RegExp(`${TIMING_PREFIX} (\\d+) requests, p50 (\\S+) ms, p99 (\\S+) ms, max (\\S+) ms`).exec(
    stderr,
  );
  return m ? { requests: Number(m[1]), p50: Number(m[2]), p99: Number(m[3]), max: Number(m[4]) } : null;
}

function publicParticipant(p: ParticipantRow) {
  return {
    participant: p.id,
    simulated: p.simulated,
    age: p.age,
    gender: p.gender,
    pattern: p.pattern,
    createdAt: p.createdAt,
    finishedAt: p.finishedAt,
    completionCode: p.completionCode,
    trials: p.assignment.trials,
  };
}

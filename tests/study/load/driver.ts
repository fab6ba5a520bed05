/**
 * Participants over HTTP against a running study server, `concurrency` at a time: each creates a
 * session, answers every trial of its assignment (pairwise: seeded picks) and finishes. Records every
 * reply's latency and what the server acknowledged (201, or 200 for an identical repeat), so a run can be
 * checked against what is stored afterwards. A request that gets no reply (the server was killed) is
 * sent again until the server answers: its first outcome is unknown, the repeat's is what counts. A 5xx
 * is recorded as a refusal (the server said nothing was saved) and not repeated.
 */
import { Agent, request } from 'node:http';
import { Rng } from '../../../src/core/prng.ts';

export interface SentAnswer {
  participant: number;
  trial: number;
  answers: Record<string, string>;
}

export interface LoadResult {
  requests: number;
  seconds: number;
  /** Reply latencies (ms) in completion order: the participant that sent each, when it came (s). */
  latencies: { ms: number; participant: number; at: number }[];
  sessionsAcked: number;
  /** Sign-ups that got no reply and were not retried (a participant may or may not exist for each). */
  sessionsUnknown: number;
  sessionsRefused: { status: number; message: string }[];
  acked: SentAnswer[];
  refused: (SentAnswer & { status: number; message: string })[];
  finished: number;
  /** Requests sent again after getting no reply. */
  resent: number;
  /** 4xx replies other than the expected ones (must stay 0). */
  unexpected: { status: number; url: string; body: string }[];
}

interface Session {
  token: string;
  participant: number;
  trials: { index: number; stimuli: { id: string }[] }[];
}

export interface LoadOptions {
  baseUrl: () => string;
  participants: number;
  concurrency: number;
  seed?: string;
  /** Give up on a request that gets no reply for this long (ms). */
  downForMs?: number;
  /** Called after every reply (fault runs kill or break the server at chosen points). */
  onReply?: (done: number, status: number) => void | Promise<void>;
}

const sleep = (ms: number) => new Promise((r) => setTimeout(r, ms));

/**
 * One JSON POST over a kept-alive connection (node:http: the client shares the CPU with the server it
 * measures, and costs about half of what fetch does per request). Rejects with the socket's error
 * (its `code`, e.g. ECONNREFUSED) when no reply comes.
 */
function postJson(
  agent: Agent,
  url: URL,
  body: unknown,
  token?: string,
): Promise<{ status: number; text: string }> {
  const data = Buffer.from(JSON.stringify(body));
  return new Promise((resolve, reject) => {
    const req = request(
      url,
      {
        agent,
        method: 'POST',
        headers: {
          'content-type': 'application/json',
          'content-length': data.length,
          ...(token ? { authorization: `Bearer ${token}` } : {}),
        },
      },
      (res) => {
        const chunks: Buffer[] = [];
        res.on('data', (c: Buffer) => chunks.push(c));
        res.on('end', () => resolve({ status: res.statusCode ?? 0, text: Buffer.concat(chunks).toString() }));
        res.on('error', reject);
      },
    );
    req.on('error', reject);
    req.end(data);
  });
}

export async function runLoad(o: LoadOptions): Promise<LoadResult> {
  const r: LoadResult = {
    requests: 0,
    seconds: 0,
    latencies: [],
    sessionsAcked: 0,
    sessionsUnknown: 0,
    sessionsRefused: [],
    acked: [],
    refused: [],
    finished: 0,
    resent: 0,
    unexpected: [],
  };
  const questions = await fetchQuestions(o.baseUrl);
  const started = performance.now();
  const downFor = o.downForMs ?? 60_000;
  const agent = new Agent({ keepAlive: true, maxSockets: o.concurrency });

  /** One request, repeated while the server does not answer. null: no reply within downFor. */
  const call = async (
    participant: number,
    url: string,
    body: unknown,
    token?: string,
    retry = true,
  ): Promise<{ status: number; json: Record<string, unknown> } | null> => {
    const t0 = performance.now();
    let reply: { status: number; json: Record<string, unknown> } | null = null;
    for (let attempt = 0; !reply; attempt++) {
      const s0 = performance.now();
      try {
        const res = await postJson(agent, new URL(url, o.baseUrl()), body, token);
        const text = res.text;
        r.requests++;
        const end = performance.now();
        r.latencies.push({ ms: end - s0, participant, at: (end - started) / 1000 });
        reply = { status: res.status, json: text ? (JSON.parse(text) as Record<string, unknown>) : {} };
      } catch (e) {
        // A refused connection never reached the server: sending it again is always safe.
        const refused = (e as { code?: string }).code === 'ECONNREFUSED';
        if ((!retry && !refused) || performance.now() - t0 > downFor) return null;
        if (attempt === 0) r.resent++;
        await sleep(50);
      }
    }
    // Outside the try: a failure of the hook is the harness's, not a lost connection.
    await o.onReply?.(r.requests, reply.status);
    return reply;
  };

  const one = async (i: number) => {
    const rng = new Rng(`${o.seed ?? 'load'}:${i}`);
    // A sign-up cut off mid-request is not repeated: it may have created a participant nobody holds.
    const s = await call(i, '/api/sessions', { consent: true, age: 20 + rng.int(50) }, undefined, false);
    if (s === null) {
      r.sessionsUnknown++;
      return;
    }
    if (s.status >= 500) {
      r.sessionsRefused.push({ status: s.status, message: String(s.json.message) });
      return;
    }
    if (s.status !== 201) {
      r.unexpected.push({ status: s.status, url: '/api/sessions', body: JSON.stringify(s.json) });
      return;
    }
    r.sessionsAcked++;
    const sess = s.json as unknown as Session;
    let complete = true;
    for (const t of sess.trials) {
      const pick = t.stimuli[rng.int(t.stimuli.length)].id;
      const answers = Object.fromEntries(questions.map((q) => [q, pick]));
      const sent = { participant: sess.participant, trial: t.index, answers };
      const body = {
        trial: t.index,
        stimuli: t.stimuli.map((x) => x.id),
        answers,
        plays: 1,
        elapsedMs: 9000,
      };
      const a = await call(i, '/api/session/responses', body, sess.token);
      if (a === null) throw new Error(`participant ${i}: the server did not come back within ${downFor} ms`);
      if (a.status === 201 || a.status === 200) r.acked.push(sent);
      else if (a.status >= 500) {
        r.refused.push({ ...sent, status: a.status, message: String(a.json.message) });
        complete = false;
      } else {
        r.unexpected.push({ status: a.status, url: '/api/session/responses', body: JSON.stringify(a.json) });
        complete = false;
      }
    }
    if (!complete) return;
    const f = await call(i, '/api/session/finish', {}, sess.token);
    if (f?.status === 200) r.finished++;
    else if (f && f.status < 500)
      r.unexpected.push({ status: f.status, url: '/api/session/finish', body: JSON.stringify(f.json) });
  };

  const t0 = performance.now();
  let next = 0;
  try {
    await Promise.all(
      Array.from({ length: Math.min(o.concurrency, o.participants) }, async () => {
        while (next < o.participants) await one(next++);
      }),
    );
  } finally {
    agent.destroy();
  }
  r.seconds = (performance.now() - t0) / 1000;
  return r;
}

async function fetchQuestions(baseUrl: () => string): Promise<string[]> {
  const res = await fetch(new URL('/api/study', baseUrl()));
  const j = (await res.json()) as { questions: { id: string }[] };
  return j.questions.map((q) => q.id);
}

/** The q-quantile (0..1) of the values, by the nearest-rank method. */
export function quantile(values: readonly number[], q: number): number {
  if (values.length === 0) return Number.NaN;
  const s = [...values].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.max(0, Math.ceil(q * s.length) - 1))];
}

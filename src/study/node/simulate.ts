/**
 * The dry run: seeded simulated participants go through the real API (fastify inject on an in-process
 * server, or HTTP to a running one): create a session (flagged simulated), answer every trial as
 * assigned, finish.
 */
import type { FastifyInstance } from 'fastify';
import { Rng } from '../../core/prng.ts';
import type { SessionCreated } from '../api-schemas.ts';
import type { Assignment } from '../assignment.ts';
import type { StudyManifest } from '../manifest.ts';
import { SIMULATOR_HEADER, simulatorTokenOf } from './server.ts';
import { SimulatedParticipant, simulatedDemographics } from '../simulated-participant.ts';

type Call = (
  method: 'GET' | 'POST',
  url: string,
  body?: unknown,
  token?: string,
) => Promise<{ status: number; json: unknown }>;

/** Calls an in-process server, with its simulator credential (so sessions may be flagged simulated). */
export function injectCall(app: FastifyInstance): Call {
  const simulator = simulatorTokenOf(app);
  return async (method, url, body, token) => {
    const r = await app.inject({
      method,
      url,
      payload: body === undefined ? undefined : JSON.stringify(body),
      headers: {
        ...(body === undefined ? {} : { 'content-type': 'application/json' }),
        ...(token ? { authorization: `Bearer ${token}` } : {}),
        ...(simulator ? { [SIMULATOR_HEADER]: simulator } : {}),
      },
    });
    return { status: r.statusCode, json: r.body ? JSON.parse(r.body) : null };
  };
}

/** Calls a running server; `simulatorToken` is the credential it was started with (StudyServerOptions). */
export function httpCall(base: string, simulatorToken?: string): Call {
  return async (method, url, body, token) => {
    const r = await fetch(new URL(url, base), {
      method,
      body: body === undefined ? undefined : JSON.stringify(body),
      headers: {
        ...(body === undefined ? {} : { 'content-type': 'application/json' }),
        ...(token ? { authorization: `Bearer ${token}` } : {}),
        ...(simulatorToken ? { [SIMULATOR_HEADER]: simulatorToken } : {}),
      },
    });
    const text = await r.text();
    return { status: r.status, json: text ? JSON.parse(text) : null };
  };
}

export async function simulateParticipants(
  m: StudyManifest,
  call: Call,
  count: number,
  seed = 1,
  onProgress?: (done: number) => void,
): Promise<{ finished: number; answers: number }> {
  const rng = new Rng(`${seed}:${m.name}:simulation`);
  let finished = 0;
  let answers = 0;
  for (let i = 0; i < count; i++) {
    const pr = rng.fork(i);
    const demo = simulatedDemographics(pr.fork('demographics'));
    const s = await call('POST', '/api/sessions', { consent: true, ...demo, simulated: true });
    if (s.status !== 201)
      throw new Error(
        `simulated participant ${i + 1}: session refused (${s.status} ${JSON.stringify(s.json)})`,
      );
    const sess = s.json as SessionCreated;
    const a: Assignment = {
      participant: sess.participant,
      pattern: 0,
      trials: sess.trials.map((t) => ({
        index: t.index,
        sampleId: t.sampleId,
        stimuli: t.stimuli.map((x) => x.id),
      })),
    };
    const sim = new SimulatedParticipant(m, pr.fork('answers').seed);
    for (const t of a.trials) {
      const { answers: ans, plays } = sim.answer(a, t.index);
      const r = await call(
        'POST',
        '/api/session/responses',
        {
          trial: t.index,
          stimuli: t.stimuli,
          answers: ans,
          plays,
          elapsedMs: Math.round(20_000 + 20_000 * pr.next()),
        },
        sess.token,
      );
      if (r.status !== 201)
        throw new Error(
          `simulated participant ${i + 1}, trial ${t.index}: ${r.status} ${JSON.stringify(r.json)}`,
        );
      answers += Object.keys(ans).length;
    }
    const f = await call('POST', '/api/session/finish', {}, sess.token);
    if (f.status !== 200)
      throw new Error(
        `simulated participant ${i + 1}: finish refused (${f.status} ${JSON.stringify(f.json)})`,
      );
    finished++;
    onProgress?.(finished);
  }
  return { finished, answers };
}

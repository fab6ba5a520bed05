/** Every reply of the study API parses with the shared schema the page takes its types from, for every design. */
import { rmSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import {
  adminSummary,
  apiErrorBody,
  finished,
  responseSaved,
  sessionCreated,
  sessionState,
  studyInfo,
} from '../../src/study/api-schemas.ts';
import { designIds } from '../../src/study/designs/index.ts';
import { buildStudyServer } from '../../src/study/node/server.ts';
import { injectCall } from '../../src/study/node/simulate.ts';
import { SimulatedParticipant } from '../../src/study/simulated-participant.ts';
import { openStudyStore } from '../../src/study/node/study-files.ts';
import { makeStudyDir } from './fixture.ts';

describe('study API replies match the shared schemas', () => {
  it.each(designIds())('%s', async (design) => {
    const { dir, manifest: m } = makeStudyDir(design, 3);
    const store = await openStudyStore(dir, m);
    const app = await buildStudyServer({
      studyDir: dir,
      manifest: m,
      store,
      adminToken: 'admin',
      pageDir: null,
    });
    const call = injectCall(app);
    const info = studyInfo.parse((await call('GET', '/api/study')).json);
    expect(info.design).toBe(design);
    const s = sessionCreated.parse((await call('POST', '/api/sessions', { consent: true })).json);
    expect(s.trials[0].stimuli).toHaveLength(info.stimuliPerTrial);
    const sim = new SimulatedParticipant(m, 1);
    const a = {
      participant: s.participant,
      pattern: 0,
      trials: s.trials.map((t) => ({ ...t, stimuli: t.stimuli.map((x) => x.id) })),
    };
    for (const t of a.trials) {
      const body = {
        trial: t.index,
        stimuli: t.stimuli,
        answers: sim.answer(a, t.index).answers,
        plays: 1,
        elapsedMs: 1,
      };
      const r = await call('POST', '/api/session/responses', body, s.token);
      expect(r.status).toBe(201);
      responseSaved.parse(r.json);
      responseSaved.parse((await call('POST', '/api/session/responses', body, s.token)).json);
    }
    sessionState.parse((await call('GET', '/api/session', undefined, s.token)).json);
    finished.parse((await call('POST', '/api/session/finish', {}, s.token)).json);
    const summary = adminSummary.parse(
      (await app.inject({ url: '/api/admin/summary', headers: { authorization: 'Bearer admin' } })).json(),
    );
    expect(summary).toMatchObject({
      participants: 1,
      finished: 1,
      responses: 3,
      answers: 3 * m.questions.length,
    });
    expect(summary.conditions.reduce((n, c) => n + c.answers, 0)).toBe(3 * m.questions.length);
    apiErrorBody.parse((await call('GET', '/api/session')).json);
    await app.close();
    store.close();
    rmSync(dir, { recursive: true, force: true });
  });
});

/**
 * A study design is a plugin: this file alone defines and registers a new one (a yes/no question on
 * one clip) and runs the whole kit on it (prepare from the hand-made corpus, simulated participants
 * through the real API, analysis with its text and figure) without any other file knowing of it.
 */
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { z } from 'zod';
import { afterAll, describe, expect, it } from 'vitest';
import { wilsonInterval } from '../../src/evaluation/stats/wilson.ts';
import { registerDesign, type StudyDesign, unregisterDesign } from '../../src/study/designs/index.ts';
import { parseManifest } from '../../src/study/manifest.ts';
import { storeAnalysis, writeAnalysis } from '../../src/study/node/analyze.ts';
import { prepareStudy } from '../../src/study/node/prepare.ts';
import { buildStudyServer } from '../../src/study/node/server.ts';
import { injectCall, simulateParticipants } from '../../src/study/node/simulate.ts';
import { openStudyStore } from '../../src/study/node/study-files.ts';
import { registerStimulusSource } from '../../src/study/stimulus-sources.ts';
import { decodeWav } from '../../src/formats/wav.ts';

const REPO = path.resolve(import.meta.dirname, '../..');
const tmp = mkdtempSync(path.join(os.tmpdir(), 'laughmotion-design-plugin-'));

type YesShare = { condition: string; n: number; yes: number; share: number; ci95: [number, number] }[];

/** "Is this a real person laughing?" yes/no, one clip per trial, counterbalanced by a Latin square. */
const realOrNot: StudyDesign<YesShare> = {
  id: 'real-or-not',
  label: 'yes/no: is this a real person laughing?',
  intro: 'Each clip shows the character laughing. Say whether its movements were recorded from a person.',
  watchTarget: 'the clip',
  renderer: 'yes-no',
  conditions: [
    { id: 'ctplhmm', label: 'CTPLHMM', source: { kind: 'synthesized', model: 'ctplhmm' } },
    { id: 'human', label: 'Recorded', source: { kind: 'recorded' } },
  ],
  stimuliPerTrial: 1,
  questions: [{ id: 'real', short: 'Real?', text: 'Were these movements recorded from a real person?' }],
  scale: null,
  patterns: (m) => m.conditions.length,
  trialStimuli: (m, i, g) => [m.samples[i].stimuli[(i + g) % m.conditions.length].id],
  answerSchema: () => z.enum(['yes', 'no'], { error: '"yes" or "no"' }),
  storeAnswer: (v, t) => ({
    stimulusId: t.stimuli[0].id,
    condition: t.stimuli[0].condition,
    value: v === 'yes' ? 1 : 0,
  }),
  simulator: (_m, rng) => (t) => ({
    real: rng.next() < (t.stimuli[0].condition === 'human' ? 0.8 : 0.4) ? 'yes' : 'no',
  }),
  analyze: (m, rows) =>
    m.conditions.map((c) => {
      const r = rows.filter((x) => x.condition === c.id);
      const yes = r.filter((x) => x.value === 1).length;
      return {
        condition: c.id,
        n: r.length,
        yes,
        share: yes / r.length,
        ci95: wilsonInterval(yes, r.length),
      };
    }),
  report: (res) => res.map((c) => `${c.condition}: ${c.yes}/${c.n} said real`),
  figure: (res) => ({
    data: { values: res },
    mark: 'bar',
    encoding: {
      x: { field: 'condition', type: 'nominal' },
      y: { field: 'share', type: 'quantitative', title: 'share "real"' },
    },
  }),
};

afterAll(() => {
  unregisterDesign(realOrNot.id);
  rmSync(tmp, { recursive: true, force: true });
});

describe('a study design registered from a test file alone', () => {
  it('prepare -> simulate (through the API) -> analyze, with text and figure', async () => {
    registerDesign(realOrNot);
    const dir = path.join(tmp, 'real1');
    const m = await prepareStudy({
      bundle: path.join(REPO, 'models/default.json'),
      corpus: path.join(REPO, 'tests/fixtures/handmade-corpus'),
      testSubject: 's01',
      design: 'real-or-not',
      out: dir,
      featureCache: null,
    });
    // The manifest is the design's: its conditions, its one question, no rating scale; it reads back.
    expect(parseManifest(readFileSync(path.join(dir, 'manifest.json'), 'utf8'))).toEqual(m);
    expect(m.conditions.map((c) => c.id)).toEqual(['ctplhmm', 'human']);
    expect(m.questions.map((q) => q.id)).toEqual(['real']);
    expect(m.likert).toBeNull();
    for (const s of m.samples) expect(s.stimuli).toHaveLength(2);

    const store = await openStudyStore(dir, m);
    const app = await buildStudyServer({
      studyDir: dir,
      manifest: m,
      store,
      adminToken: 'admin',
      pageDir: null,
      limits: {
        sessionsPerIp: { max: 1e6, windowMs: 60_000 },
        requestsPerIp: { max: 1e6, windowMs: 60_000 },
        responsesPerToken: { max: 1e6, windowMs: 60_000 },
      },
    });
    const call = injectCall(app);
    const info = (await call('GET', '/api/study')).json as Record<string, unknown>;
    expect(info).toMatchObject({ design: 'real-or-not', renderer: 'yes-no', stimuliPerTrial: 1 });
    // The server checks answers with the design's own schema.
    const s = (await call('POST', '/api/sessions', { consent: true })).json as {
      token: string;
      trials: { index: number; stimuli: { id: string }[] }[];
    };
    const t = s.trials[0];
    const bad = await call(
      'POST',
      '/api/session/responses',
      { trial: t.index, stimuli: [t.stimuli[0].id], answers: { real: 'maybe' }, plays: 1, elapsedMs: 10 },
      s.token,
    );
    expect(bad.status).toBe(400);
    expect(bad.json).toMatchObject({ field: 'answers.real', expected: '"yes" or "no"' });

    const run = await simulateParticipants(m, call, 12, 5);
    expect(run).toEqual({ finished: 12, answers: 12 * m.samples.length });
    await app.close();

    const a = storeAnalysis(m, store, { finishedOnly: true });
    store.close();
    // The analysis is the design's, on what was stored: recount the yes answers from the export.
    const rows = (await openStudyStore(dir, m, { readOnly: true })).exportRows();
    const results = a.results as YesShare;
    for (const c of results) {
      const mine = rows.filter((r) => r.condition === c.condition && r.participant > 1);
      expect(c.n).toBe(mine.length);
      expect(c.yes).toBe(mine.filter((r) => r.value === 1).length);
    }
    expect(results.reduce((n, c) => n + c.n, 0)).toBe(12 * m.samples.length);
    const out = await writeAnalysis(m, a, path.join(tmp, 'reports'));
    expect(out.text).toMatch(/12 SIMULATED participants/);
    expect(out.text).toMatch(/human: \d+\/\d+ said real/);
    for (const f of out.files) expect(existsSync(f)).toBe(true);
    expect(readFileSync(out.files[2], 'utf8')).toContain('share');
  });

  it('a stimulus source that makes its own sound: the manifest keeps it and the trial plays it', async () => {
    // A stand-in for a generated laugh: a 220 Hz tone as long as the episode, and a still body.
    registerStimulusSource({
      kind: 'test-tone',
      make: ({ episode }) => {
        const n = episode.audio.channels[0].length;
        const sr = episode.audio.sampleRate;
        const tone = Float32Array.from({ length: n }, (_, i) => 0.3 * Math.sin((2 * Math.PI * 220 * i) / sr));
        const frames = episode.motion.streams[0].length;
        return {
          motion: {
            fps: episode.motion.fps,
            streams: episode.motion.streams.map(() => new Float64Array(frames)),
          },
          audio: { sampleRate: sr, channels: [tone] },
        };
      },
    });
    const toneDesign = registerDesign({
      ...realOrNot,
      id: 'real-or-tone',
      conditions: [
        { id: 'human', label: 'Recorded', source: { kind: 'recorded' } },
        { id: 'tone', label: 'Tone', source: { kind: 'test-tone' } },
      ],
    });
    const dir = path.join(tmp, 'tone1');
    const m = await prepareStudy({
      bundle: path.join(REPO, 'models/default.json'),
      corpus: path.join(REPO, 'tests/fixtures/handmade-corpus'),
      testSubject: 's01',
      design: toneDesign.id,
      out: dir,
      featureCache: null,
    });
    for (const s of m.samples) {
      const [human, tone] = s.stimuli;
      expect(human.audio).toBeUndefined();
      expect(tone.audio).toMatch(/^stimuli\/x[0-9a-f]{8}\.wav$/);
      const wav = decodeWav(new Uint8Array(readFileSync(path.join(dir, tone.audio!))), tone.audio!);
      expect(wav.channels[0].length).toBeGreaterThan(0);
    }
    const store = await openStudyStore(dir, m);
    const app = await buildStudyServer({
      studyDir: dir,
      manifest: m,
      store,
      adminToken: 'admin',
      pageDir: null,
    });
    const call = injectCall(app);
    const sess = (await call('POST', '/api/sessions', { consent: true })).json as {
      trials: { sampleId: string; audio: string; stimuli: { id: string }[] }[];
    };
    for (const t of sess.trials) {
      const s = m.samples.find((x) => x.id === t.sampleId)!;
      const st = s.stimuli.find((x) => x.id === t.stimuli[0].id)!;
      expect(t.audio).toBe(`/${st.audio ?? s.audio}`);
      expect((await app.inject({ url: t.audio })).statusCode).toBe(200);
    }
    await app.close();
    store.close();
    unregisterDesign(toneDesign.id);
  });
});

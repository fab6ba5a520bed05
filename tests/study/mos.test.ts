/**
 * The MOS design: naturalness 1-5 of generated vs recorded motion, matched vs mismatched with the
 * sound. Prepare on the hand-made corpus (mismatched motion is made for another episode and fitted to
 * the sample's length), the Latin square, simulated participants through the API, and the analysis
 * (MOS with t intervals, Welch's tests, Holm) checked against a recount from the store.
 */
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { meanConfidenceInterval } from '../../src/evaluation/stats/t-quantile.ts';
import { welchT } from '../../src/evaluation/stats/welch-t.ts';
import { readMotionCsv } from '../../src/formats/motion-csv.ts';
import { vegaLiteToSvg } from '../../src/report/node/plot.ts';
import { analysisText } from '../../src/study/analysis.ts';
import { assign } from '../../src/study/assignment.ts';
import { holmAdjust, MOS_LABELS, type MosQuestionResult } from '../../src/study/designs/mos.ts';
import { studyFigureSpec } from '../../src/study/figure.ts';
import { validateManifest } from '../../src/study/manifest.ts';
import { storeAnalysis } from '../../src/study/node/analyze.ts';
import { prepareStudy } from '../../src/study/node/prepare.ts';
import { buildStudyServer } from '../../src/study/node/server.ts';
import { injectCall, simulateParticipants } from '../../src/study/node/simulate.ts';
import { openStudyStore } from '../../src/study/node/study-files.ts';
import { chooseDonor, fitMotionLength } from '../../src/study/stimulus-sources.ts';
import { makeManifest, makeStudyDir } from './fixture.ts';

const REPO = path.resolve(import.meta.dirname, '../..');
const CORPUS = path.join(REPO, 'tests/fixtures/handmade-corpus');
const tmp = mkdtempSync(path.join(os.tmpdir(), 'laughmotion-mos-'));
afterAll(() => rmSync(tmp, { recursive: true, force: true }));

const motionAt = (dir: string, file: string) =>
  readMotionCsv(new Uint8Array(readFileSync(path.join(dir, file))), file);

describe('MOS design: stimuli', () => {
  it('prepares four conditions; mismatched motion is made for another episode and fitted to length', async () => {
    const out = path.join(tmp, 'mos1');
    const m = await prepareStudy({
      bundle: path.join(REPO, 'models/default.json'),
      corpus: CORPUS,
      testSubject: 's01',
      design: 'mos',
      out,
      featureCache: null,
    });
    expect(m.conditions.map((c) => c.id)).toEqual([
      'ctplhmm',
      'human',
      'ctplhmm-mismatched',
      'human-mismatched',
    ]);
    expect(m.questions.map((q) => q.id)).toEqual(['naturalness']);
    expect(m.likert).toEqual({ points: 5, labels: MOS_LABELS });
    // ep01 1.0 s, ep02 0.8 s, ep10 0.7 s: a longer donor is cut (the shortest long enough); ep01, the
    // longest, takes ep02's motion and holds its last frame.
    const donors = Object.fromEntries(
      m.samples.map((s) => [
        s.episode.id,
        s.stimuli.find((x) => x.condition === 'human-mismatched')!.from?.id,
      ]),
    );
    expect(donors).toEqual({ ep01: 'ep02', ep02: 'ep01', ep10: 'ep02' });
    for (const s of m.samples) {
      expect(s.stimuli.map((x) => x.condition)).toEqual(m.conditions.map((c) => c.id));
      const by = Object.fromEntries(s.stimuli.map((x) => [x.condition, motionAt(out, x.motion)]));
      const frames = Math.round(s.durationS * by.ctplhmm.fps);
      expect(by['ctplhmm-mismatched'].streams[0]).toHaveLength(frames);
      expect(by['human-mismatched'].streams[0]).toHaveLength(frames);
      // The recorded mismatched motion is the donor's recording, frame for frame, as far as it goes.
      const donorCsv = path.join(CORPUS, 's01', `${donors[s.episode.id]}.motion.csv`);
      const donor = readMotionCsv(new Uint8Array(readFileSync(donorCsv)), donorCsv);
      const n = Math.min(frames, donor.streams[3].length);
      for (const f of [0, Math.floor(n / 2), n - 1])
        expect(by['human-mismatched'].streams[3][f]).toBeCloseTo(donor.streams[3][f], 3);
      // Matched and mismatched generated motion differ (made for different sounds).
      expect(by['ctplhmm-mismatched'].streams[3]).not.toEqual(by.ctplhmm.streams[3]);
    }
  });

  it('donor choice and length fitting', () => {
    const eps = [
      { id: 'a', durationS: 5 },
      { id: 'b', durationS: 7 },
      { id: 'c', durationS: 6 },
      { id: 'd', durationS: 9 },
    ];
    expect(chooseDonor(eps[0], eps)?.id).toBe('c');
    expect(chooseDonor(eps[0], eps, new Set(['c']))?.id).toBe('b');
    expect(chooseDonor(eps[3], eps)?.id).toBe('b');
    // Nothing long enough: the longest other, even a sample, so the held tail is shortest.
    expect(chooseDonor(eps[3], eps, new Set(['b']))?.id).toBe('b');
    expect(chooseDonor(eps[0], [eps[0]])).toBeNull();
    const mo = { fps: 10, streams: [Float64Array.from([1, 2, 3])] };
    expect(Array.from(fitMotionLength(mo, 5).streams[0])).toEqual([1, 2, 3, 3, 3]);
    expect(Array.from(fitMotionLength(mo, 2).streams[0])).toEqual([1, 2]);
  });

  it('a manifest may hold two or more of the design conditions, in the design order', () => {
    const m = makeManifest('mos', 2);
    const two = structuredClone(m) as ReturnType<typeof makeManifest>;
    two.conditions = two.conditions.filter((c) => c.id === 'human' || c.id === 'human-mismatched');
    for (const s of two.samples) s.stimuli = s.stimuli.filter((x) => x.condition.startsWith('human'));
    expect(validateManifest(two).conditions).toHaveLength(2);
    const swapped = structuredClone(two);
    swapped.conditions.reverse();
    for (const s of swapped.samples) s.stimuli.reverse();
    expect(() => validateManifest(swapped)).toThrow(/conditions\[1\]\.id/);
  });
});

describe('MOS design: assignment, simulation, analysis', () => {
  it('the Latin square shows every condition, each pattern a different one per sample', () => {
    const m = makeManifest('mos', 8);
    const seen = new Set<string>();
    for (let g = 0; g < 4; g++) {
      const a = assign(m, g + 1, g);
      expect(a.pattern).toBe(g);
      for (const t of a.trials) {
        expect(t.stimuli).toHaveLength(1);
        const s = m.samples.find((x) => x.id === t.sampleId)!;
        seen.add(`${s.id}:${s.stimuli.find((x) => x.id === t.stimuli[0])!.condition}`);
      }
    }
    expect(seen.size).toBe(8 * 4); // over the 4 patterns each sample is shown in each condition once
  });

  it('40 simulated participants through the API: balanced, MOS per condition, Welch and Holm', async () => {
    const { dir, manifest: m } = makeStudyDir('mos', 8);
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
    await simulateParticipants(m, call, 40, 2);
    const summary = (
      await app.inject({ url: '/api/admin/summary', headers: { authorization: 'Bearer admin' } })
    ).json();
    // 40 participants over 4 patterns: every clip rated 10 times.
    expect(Object.values(summary.ratingsPerClip)).toEqual(new Array(32).fill(10));
    expect(summary.conditions.map((c: { answers: number }) => c.answers)).toEqual([80, 80, 80, 80]);
    await app.close();

    const a = storeAnalysis(m, store, { finishedOnly: true });
    const [q] = a.results as MosQuestionResult[];
    const rows = store.exportRows();
    store.close();
    const values = (c: string) => rows.filter((r) => r.condition === c).map((r) => r.value as number);
    for (const c of m.conditions) {
      const ci = meanConfidenceInterval(values(c.id));
      expect(q.cells[c.id]).toEqual({ n: 80, mean: ci.mean, sd: ci.sd, ci95: [ci.lo, ci.hi] });
    }
    expect(q.contrasts.map((k) => [k.a, k.b])).toEqual([
      ['ctplhmm', 'human'],
      ['ctplhmm', 'ctplhmm-mismatched'],
      ['human', 'human-mismatched'],
      ['ctplhmm-mismatched', 'human-mismatched'],
    ]);
    for (const k of q.contrasts) expect(k.welch).toEqual(welchT(values(k.a), values(k.b)));
    expect(q.contrasts.map((k) => k.pHolm)).toEqual(holmAdjust(q.contrasts.map((k) => k.welch!.pValue)));
    // The simulated scores were assumed (recorded matched 3.9 > generated matched 3.4 > mismatched
    // 2.6-2.8): 80 ratings per condition recover the matched-vs-mismatched gap.
    expect(q.cells.human.mean).toBeGreaterThan(q.cells['human-mismatched'].mean);
    expect(q.contrasts[2].pHolm).toBeLessThan(0.05);

    const text = analysisText(a, m);
    expect(text).toMatch(/MOS \(5-point ACR\) of Naturalness/);
    expect(text).toMatch(/matched vs mismatched sound \(recorded motion\)/);
    const svg = await vegaLiteToSvg(studyFigureSpec(a, m));
    expect(svg).toContain('SIMULATED participants');
    expect(svg).toContain('Holm p');
    rmSync(dir, { recursive: true, force: true });
  });

  it("Holm's adjustment (as statsmodels multipletests method='holm')", () => {
    // sorted 0.005, 0.01, 0.03, 0.04 -> 4*0.005, 3*0.01, 2*0.03, max(prev, 0.04)
    expect(holmAdjust([0.01, 0.04, 0.03, 0.005]).map((x) => +x.toFixed(10))).toEqual([
      0.03, 0.06, 0.06, 0.02,
    ]);
    expect(holmAdjust([0.5, 0.9])).toEqual([1, 1]);
    expect(holmAdjust([Number.NaN, 0.01])).toEqual([Number.NaN, 0.01]);
  });
});

import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { readMotionCsv } from '../../src/formats/motion-csv.ts';
import { decodeWav } from '../../src/formats/wav.ts';
import { chooseByDuration } from '../../src/study/episode-choice.ts';
import { parseManifest } from '../../src/study/manifest.ts';
import { prepareStudy } from '../../src/study/node/prepare.ts';

const REPO = path.resolve(import.meta.dirname, '../..');
const CORPUS = path.join(REPO, 'tests/fixtures/handmade-corpus');
const BUNDLE = path.join(REPO, 'models/default.json');
const tmp = mkdtempSync(path.join(os.tmpdir(), 'laughmotion-prepare-'));
afterAll(() => rmSync(tmp, { recursive: true, force: true }));

describe('episode choice by duration', () => {
  it('minimises the summed distance to the paper durations, order-preserving', () => {
    const c = [3, 8.8, 9.8, 10.0, 10.2, 14.3, 14.7, 30].map((d, i) => ({ id: `e${i}`, durationS: d }));
    expect(chooseByDuration(c, [9, 10, 18, 26, 27]).map((x) => x.durationS)).toEqual([
      8.8, 10.0, 14.3, 14.7, 30,
    ]);
    // Exhaustive check on a small case: no other 3-subset is better.
    const d = [1, 4, 5, 9, 11, 12].map((x, i) => ({ id: `f${i}`, durationS: x }));
    const t = [4, 10, 11];
    const best = chooseByDuration(d, t);
    const cost = (xs: { durationS: number }[]) => xs.reduce((s, x, i) => s + Math.abs(x.durationS - t[i]), 0);
    for (let a = 0; a < 6; a++)
      for (let b = a + 1; b < 6; b++)
        for (let e = b + 1; e < 6; e++)
          expect(cost(best)).toBeLessThanOrEqual(cost([d[a], d[b], d[e]]) + 1e-12);
    expect(chooseByDuration(d.slice(0, 2), t)).toHaveLength(2);
  });
});

describe('study prepare on a corpus in the documented formats (hand-made fixture)', () => {
  it('likert: CTPLHMM vs the recorded motion, same audio and face per sample, opaque ids', async () => {
    const out = path.join(tmp, 'lk');
    const m = await prepareStudy({
      bundle: BUNDLE,
      corpus: CORPUS,
      testSubject: 's02',
      design: 'likert',
      out,
      featureCache: null,
    });
    expect(parseManifest(readFileSync(path.join(out, 'manifest.json'), 'utf8'))).toEqual(m);
    expect(m.simulatedCorpus).toBe(false);
    expect(m.dataNote).toMatch(/handmade-corpus/);
    expect(m.conditions.map((c) => c.id)).toEqual(['ctplhmm', 'human']);
    expect(m.samples).toHaveLength(2);
    for (const s of m.samples) {
      expect(decodeWav(new Uint8Array(readFileSync(path.join(out, s.audio))), s.audio).channels).toHaveLength(
        1,
      );
      const face = JSON.parse(readFileSync(path.join(out, s.face), 'utf8'));
      expect(face.names).toContain('jawOpen');
      for (const st of s.stimuli) {
        expect(st.id).toMatch(/^x[0-9a-f]{8}$/);
        expect(st.motion).not.toMatch(/human|ctplhmm/);
        const mo = readMotionCsv(new Uint8Array(readFileSync(path.join(out, st.motion))), st.motion);
        expect(mo.streams).toHaveLength(6);
      }
      // The human stimulus is the recorded motion of the episode.
      const human = s.stimuli.find((x) => x.condition === 'human')!;
      const rec = readMotionCsv(
        new Uint8Array(readFileSync(path.join(CORPUS, 's02', `${s.episode.id}.motion.csv`))),
        'x',
      );
      const got = readMotionCsv(new Uint8Array(readFileSync(path.join(out, human.motion))), 'y');
      expect(got.streams[3].length).toBe(rec.streams[3].length);
      expect(Math.abs(got.streams[3][10] - rec.streams[3][10])).toBeLessThan(1e-3);
    }
    // Same seed and name -> the same stimuli, byte for byte.
    const firstMotion = readFileSync(path.join(out, m.samples[0].stimuli[0].motion), 'utf8');
    const again = await prepareStudy({
      bundle: BUNDLE,
      corpus: CORPUS,
      testSubject: 's02',
      design: 'likert',
      out,
      featureCache: null,
    });
    expect(again.samples).toEqual(m.samples);
    expect(readFileSync(path.join(out, again.samples[0].stimuli[0].motion), 'utf8')).toBe(firstMotion);
  });

  it('refuses a subject the bundle was trained on, and never overwrites collected responses', async () => {
    const bundle = JSON.parse(readFileSync(BUNDLE, 'utf8'));
    const trained = bundle.provenance.trainingSubjects[0];
    await expect(
      prepareStudy({
        bundle: BUNDLE,
        corpus: path.join(REPO, 'data/corpus'),
        testSubject: trained,
        design: 'pairwise',
        out: path.join(tmp, 'x'),
      }),
    ).rejects.toThrow(/not held out/);
    const out = path.join(tmp, 'pw');
    await prepareStudy({
      bundle: BUNDLE,
      corpus: CORPUS,
      testSubject: 's02',
      design: 'pairwise',
      out,
      featureCache: null,
    });
    writeFileSync(path.join(out, 'responses.sqlite'), 'x');
    await expect(
      prepareStudy({
        bundle: BUNDLE,
        corpus: CORPUS,
        testSubject: 's02',
        design: 'pairwise',
        out,
        featureCache: null,
      }),
    ).rejects.toThrow(/already holds responses/);
    expect(existsSync(path.join(out, 'manifest.json'))).toBe(true);
    await expect(
      prepareStudy({
        bundle: BUNDLE,
        corpus: CORPUS,
        testSubject: 's09',
        design: 'pairwise',
        out: path.join(tmp, 'y'),
        featureCache: null,
      }),
    ).rejects.toThrow(/s09/);
  });
});

import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { binomialTestTwoSided } from '../../src/evaluation/stats/binomial.ts';
import { meanConfidenceInterval, studentTQuantile } from '../../src/evaluation/stats/t-quantile.ts';
import { welchT } from '../../src/evaluation/stats/welch-t.ts';
import { analyzeStudy, type AnswerRow } from '../../src/study/analysis.ts';
import type { LikertQuestionResult } from '../../src/study/designs/likert.ts';
import type { PairwiseQuestionResult } from '../../src/study/designs/pairwise.ts';
import { makeManifest } from './fixture.ts';

/** scipy 1.17.1 values (tests/study/fixtures/make_reference.py). */
const ref = JSON.parse(
  readFileSync(path.join(import.meta.dirname, 'fixtures/scipy-study-reference.json'), 'utf8'),
);
const rel = (a: number, b: number) => Math.abs(a - b) / Math.max(1e-300, Math.abs(b));

describe('exact binomial test (scipy binomtest)', () => {
  it('matches scipy two-sided p-values', () => {
    for (const c of ref.binomtest)
      expect(rel(binomialTestTwoSided(c.k, c.n, c.p), c.pValue), `${c.k}/${c.n}`).toBeLessThan(1e-9);
  });
  it('is 1 at the expected count and rejects bad input', () => {
    expect(binomialTestTwoSided(5, 10)).toBe(1);
    expect(() => binomialTestTwoSided(11, 10)).toThrow(RangeError);
    expect(() => binomialTestTwoSided(1.5, 10)).toThrow(RangeError);
  });
});

describe('t quantile and t confidence interval of a mean', () => {
  it('inverts the t CDF as scipy t.ppf', () => {
    for (const c of ref.tppf)
      expect(rel(studentTQuantile(c.p, c.df), c.t), `p=${c.p} df=${c.df}`).toBeLessThan(1e-10);
  });
  it('mean CI matches scipy', () => {
    for (const c of ref.meanCi) {
      const r = meanConfidenceInterval(c.x);
      expect(rel(r.mean, c.mean)).toBeLessThan(1e-14);
      expect(rel(r.lo, c.lo)).toBeLessThan(1e-10);
      expect(rel(r.hi, c.hi)).toBeLessThan(1e-10);
    }
  });
});

describe('study analysis against the algorithms.md reference values', () => {
  it('pairwise: 45 of 60 choices -> Wilson [0.62768, 0.84223] (algorithms.md 5.4) and scipy binomial p', () => {
    const m = makeManifest('pairwise', 5);
    const rows: AnswerRow[] = [];
    for (let i = 0; i < 60; i++)
      rows.push({
        participant: Math.floor(i / 5),
        sampleId: m.samples[i % 5].id,
        question: 'naturalness',
        condition: i < 45 ? 'ctplhmm' : 'tplhmm',
        value: null,
      });
    // 7 of 10 on another question.
    for (let i = 0; i < 10; i++)
      rows.push({
        participant: i,
        sampleId: 'sample1',
        question: 'intensity',
        condition: i < 7 ? 'ctplhmm' : 'tplhmm',
        value: null,
      });
    const a = analyzeStudy(m, rows, { total: 12, finished: 12, simulated: 0 });
    const nat = (a.results as PairwiseQuestionResult[]).find((q) => q.question === 'naturalness')!;
    expect([nat.k, nat.n]).toEqual([45, 60]);
    expect(Math.abs(nat.ci95[0] - 0.6276792992295218)).toBeLessThan(1e-14);
    expect(Math.abs(nat.ci95[1] - 0.8422347746994333)).toBeLessThan(1e-14);
    expect(
      rel(nat.pValue, ref.binomtest.find((c: { k: number; n: number }) => c.k === 45 && c.n === 60).pValue),
    ).toBeLessThan(1e-9);
    const int = (a.results as PairwiseQuestionResult[]).find((q) => q.question === 'intensity')!;
    expect(Math.abs(int.ci95[0] - 0.39677814746114526)).toBeLessThan(1e-14);
    expect(Math.abs(int.ci95[1] - 0.892208732593699)).toBeLessThan(1e-14);
    expect(int.pValue).toBeCloseTo(0.34375, 12);
    const none = (a.results as PairwiseQuestionResult[]).find((q) => q.question === 'synchronisation')!;
    expect(none.n).toBe(0);
  });

  it("Likert: Welch's t equals algorithms.md 5.5 test 1 and scipy on Likert-like data", () => {
    const m = makeManifest('likert', 5);
    const x = [27.5, 21.0, 19.0, 23.6, 17.0, 17.9, 16.9, 20.1, 21.9, 22.6, 23.1, 19.6, 19.0, 21.7, 21.4];
    const y = [27.1, 22.0, 20.8, 23.4, 23.4, 23.5, 25.8, 22.0, 24.8, 20.2, 21.9, 22.1, 22.9, 20.5, 24.4];
    const rows: AnswerRow[] = [
      ...x.map((value, i) => ({
        participant: i,
        sampleId: 'sample1',
        question: 'naturalness' as const,
        condition: 'ctplhmm' as const,
        value,
      })),
      ...y.map((value, i) => ({
        participant: 100 + i,
        sampleId: 'sample1',
        question: 'naturalness' as const,
        condition: 'human' as const,
        value,
      })),
      ...ref.welchLikert.x.map((value: number, i: number) => ({
        participant: i,
        sampleId: 'sample2',
        question: 'intensity' as const,
        condition: 'ctplhmm' as const,
        value,
      })),
      ...ref.welchLikert.y.map((value: number, i: number) => ({
        participant: i,
        sampleId: 'sample2',
        question: 'intensity' as const,
        condition: 'human' as const,
        value,
      })),
    ];
    const a = analyzeStudy(m, rows, { total: 30, finished: 30, simulated: 0 });
    const nat = (a.results as LikertQuestionResult[]).find((q) => q.question === 'naturalness')!;
    expect(rel(nat.welch!.t, -2.455356398286006)).toBeLessThan(1e-12);
    expect(rel(nat.welch!.df, 24.988529290231416)).toBeLessThan(1e-12);
    expect(rel(nat.welch!.pValue, 0.021378001462866992)).toBeLessThan(1e-11);
    const int = (a.results as LikertQuestionResult[]).find((q) => q.question === 'intensity')!;
    const w = welchT(ref.welchLikert.x, ref.welchLikert.y);
    expect(rel(int.welch!.t, ref.welchLikert.t)).toBeLessThan(1e-12);
    expect(rel(int.welch!.pValue, ref.welchLikert.p)).toBeLessThan(1e-10);
    expect(int.welch!.t).toBe(w.t);
    expect(rel(int.cells.ctplhmm.ci95[0], ref.meanCi[0].lo)).toBeLessThan(1e-10);
    expect(rel(int.cells.human.ci95[1], ref.meanCi[1].hi)).toBeLessThan(1e-10);
  });
});

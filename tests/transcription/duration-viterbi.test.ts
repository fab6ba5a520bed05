import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import {
  decodeSegments,
  durationLogTable,
  type FrameSegment,
  type SegmentModel,
} from '../../src/transcription/duration-viterbi.ts';
import { fitSegmentModel } from '../../src/transcription/segment-model-fit.ts';
import { parseSidecar } from '../../src/transcription/phone-model.ts';
import { useViterbiKernel } from '../../src/transcription/viterbi-kernel.ts';
import { readFileSync } from 'node:fs';

const K = 4;

/** A true segmentation and noisy posteriors: the true class gets ~0.6 on average, frames flip. */
function synthetic(rng: Rng, nSeg: number): { truth: FrameSegment[]; post: Float32Array; T: number } {
  const truth: FrameSegment[] = [];
  let t = 0;
  let prev = -1;
  for (let i = 0; i < nSeg; i++) {
    let label = rng.int(K);
    while (label === prev) label = rng.int(K);
    const d = 8 + rng.int(25);
    truth.push({ label, start: t, end: t + d });
    t += d;
    prev = label;
  }
  const T = t;
  const post = new Float32Array(T * K);
  for (const s of truth) {
    for (let f = s.start; f < s.end; f++) {
      // 25% of frames look like a random other class (the frame-wise argmax then errs there).
      const winner = rng.next() < 0.25 ? rng.int(K) : s.label;
      let sum = 0;
      for (let j = 0; j < K; j++) {
        const v = (j === winner ? 4 : 1) * (0.5 + rng.next());
        post[f * K + j] = v;
        sum += v;
      }
      for (let j = 0; j < K; j++) post[f * K + j] /= sum;
    }
  }
  return { truth, post, T };
}

function uniformModel(minFrames: number, maxFrames: number, logSd = 0.5): SegmentModel {
  const lp = Math.log(1 / K);
  return {
    nClasses: K,
    active: new Array(K).fill(true),
    logPrior: new Array(K).fill(lp),
    logInitial: new Array(K).fill(lp),
    logTransition: Array.from({ length: K }, (_, i) =>
      Array.from({ length: K }, (_, j) => (i === j ? Math.log(0.01) : Math.log(0.99 / (K - 1)))),
    ),
    durations: new Array(K).fill(0).map(() => ({ minFrames, maxFrames, logMean: Math.log(18), logSd })),
  };
}

function frameErrors(a: FrameSegment[], b: FrameSegment[], T: number): number {
  const la = new Int32Array(T);
  const lb = new Int32Array(T);
  for (const s of a) la.fill(s.label, s.start, s.end);
  for (const s of b) lb.fill(s.label, s.start, s.end);
  let e = 0;
  for (let t = 0; t < T; t++) if (la[t] !== lb[t]) e++;
  return e;
}

describe('duration-aware Viterbi (HSMM)', () => {
  it('duration tables are normalised over [min, max] and -Infinity outside', () => {
    const tab = durationLogTable({ minFrames: 3, maxFrames: 40, logMean: Math.log(10), logSd: 0.4 });
    let s = 0;
    for (let d = 0; d < tab.length; d++) if (Number.isFinite(tab[d])) s += Math.exp(tab[d]);
    expect(s).toBeCloseTo(1, 10);
    expect(tab[2]).toBe(Number.NEGATIVE_INFINITY);
    expect(tab.length).toBe(41);
    // The mode is near the median 10 (log-normal with the 1/d factor: exp(mu - sd^2) = 8.5).
    let arg = 0;
    for (let d = 3; d <= 40; d++) if (tab[d] > tab[arg] || arg === 0) arg = d;
    expect(arg).toBeGreaterThanOrEqual(8);
    expect(arg).toBeLessThanOrEqual(10);
  });

  it('recovers the segmentation from noisy posteriors far better than the frame-wise argmax', () => {
    const rng = new Rng(11);
    const { truth, post, T } = synthetic(rng, 40);
    const segs = decodeSegments(post, T, uniformModel(6, 60));
    // Frame-wise argmax for comparison.
    const argmax: FrameSegment[] = [];
    for (let t = 0; t < T; t++) {
      let b = 0;
      for (let j = 1; j < K; j++) if (post[t * K + j] > post[t * K + b]) b = j;
      argmax.push({ label: b, start: t, end: t + 1 });
    }
    const eHsmm = frameErrors(truth, segs, T);
    const eArg = frameErrors(truth, argmax, T);
    expect(eArg / T).toBeGreaterThan(0.1);
    expect(eHsmm / T).toBeLessThan(0.03);
    // Same number of segments and the same label sequence.
    expect(segs.map((s) => s.label)).toEqual(truth.map((s) => s.label));
    // Segments tile [0, T).
    expect(segs[0].start).toBe(0);
    expect(segs[segs.length - 1].end).toBe(T);
    for (let i = 1; i < segs.length; i++) expect(segs[i].start).toBe(segs[i - 1].end);
  });

  it('respects minimum durations: a 3-frame blip is absorbed when min is 5', () => {
    const T = 40;
    const post = new Float32Array(T * K);
    for (let t = 0; t < T; t++) {
      const c = t >= 20 && t < 23 ? 1 : 0;
      for (let j = 0; j < K; j++) post[t * K + j] = j === c ? 0.95 : 0.05 / (K - 1);
    }
    const strict = decodeSegments(post, T, uniformModel(5, 60));
    expect(strict).toEqual([{ label: 0, start: 0, end: 40 }]);
    for (const s of strict) expect(s.end - s.start).toBeGreaterThanOrEqual(5);
    // With a minimum of 1 frame and a flat duration prior the blip is kept.
    const loose = decodeSegments(post, T, uniformModel(1, 60, 5));
    expect(loose.map((s) => [s.label, s.start, s.end])).toEqual([
      [0, 0, 20],
      [1, 20, 23],
      [0, 23, 40],
    ]);
  });

  it('phones longer than maxFrames continue through the self-transition and come out merged', () => {
    const T = 200;
    const post = new Float32Array(T * K);
    for (let t = 0; t < T; t++) for (let j = 0; j < K; j++) post[t * K + j] = j === 2 ? 0.97 : 0.01;
    const segs = decodeSegments(post, T, uniformModel(3, 50));
    expect(segs).toEqual([{ label: 2, start: 0, end: 200 }]);
  });

  it('input shorter than every minimum duration still decodes (minimum relaxed), T = 0 gives nothing', () => {
    const post = new Float32Array([0.1, 0.7, 0.1, 0.1, 0.1, 0.7, 0.1, 0.1]);
    expect(decodeSegments(post, 2, uniformModel(5, 60))).toEqual([{ label: 1, start: 0, end: 2 }]);
    expect(decodeSegments(new Float32Array(0), 0, uniformModel(5, 60))).toEqual([]);
  });

  it('fitSegmentModel learns priors, bigrams and durations from reference segmentations', () => {
    const rng = new Rng(3);
    const seqs: FrameSegment[][] = [];
    for (let n = 0; n < 30; n++) {
      const seq: FrameSegment[] = [];
      let t = 0;
      // Strict cycle 0 -> 1 -> 2 -> 0 ..., class 1 short (~10), class 2 long (~40); class 3 never.
      for (let i = 0; i < 9; i++) {
        const label = i % 3;
        const d = Math.max(
          2,
          Math.round((label === 1 ? 10 : label === 2 ? 40 : 20) * Math.exp(rng.normal(0, 0.2))),
        );
        seq.push({ label, start: t, end: t + d });
        t += d;
      }
      seqs.push(seq);
    }
    const m = fitSegmentModel(seqs, K);
    expect(m.active).toEqual([true, true, true, false]);
    expect(Math.exp(m.logTransition[0][1])).toBeGreaterThan(0.9);
    expect(Math.exp(m.logTransition[1][2])).toBeGreaterThan(0.9);
    expect(m.logTransition[0][3]).toBe(Number.NEGATIVE_INFINITY);
    expect(Math.exp(m.durations[1].logMean)).toBeGreaterThan(8);
    expect(Math.exp(m.durations[1].logMean)).toBeLessThan(12);
    expect(Math.exp(m.durations[2].logMean)).toBeGreaterThan(34);
    expect(Math.exp(m.durations[2].logMean)).toBeLessThan(46);
    expect(m.durations[2].minFrames).toBeLessThan(30);
    expect(m.durations[2].maxFrames).toBeGreaterThan(50);
    const prior = m.logPrior.slice(0, 3).map(Math.exp);
    expect(prior[2]).toBeGreaterThan(prior[0]);
    expect(prior[0]).toBeGreaterThan(prior[1]);
  });

  it("the WebAssembly forward pass gives the JS loop's segments (shipped segment model, short and long inputs)", () => {
    const sm = parseSidecar(readFileSync('models/phones.json', 'utf8'), 'phones.json').segmentModel;
    const models: SegmentModel[] = [sm, { ...sm, active: sm.active.map((a, j) => a && j % 3 !== 1) }];
    const rng = new Rng(11);
    for (const model of models)
      for (const T of [1, 3, 9, 60, 900]) {
        const Kc = model.nClasses;
        const post = new Float32Array(T * Kc);
        for (let t = 0; t < T; t++) {
          let z = 0;
          for (let j = 0; j < Kc; j++) z += post[t * Kc + j] = rng.next() ** 6;
          for (let j = 0; j < Kc; j++) post[t * Kc + j] /= z;
        }
        for (const o of [{ acousticScale: 0.5, durationWeight: 0.5, transitionWeight: 1 }, {}]) {
          const wasm = decodeSegments(post, T, model, o);
          useViterbiKernel(false);
          const js = decodeSegments(post, T, model, o);
          useViterbiKernel(true);
          expect(wasm).toEqual(js);
        }
      }
  });
});

import { describe, expect, it } from 'vitest';
import { shortTermGrid } from '../../src/analysis/frame-grid.ts';
import { LAUGH_PITCH_RANGE } from '../../src/analysis/laugh-pitch-range.ts';
import {
  findPath,
  globalPeakOf,
  PathScores,
  type PitchCandidates,
  PitchFrameAnalyser,
  type PitchParams,
  praatPitch,
} from '../../src/analysis/praat-pitch.ts';
import { failUnreadable } from './fail-unreadable.ts';
import { fixtureSamples, loadFixture } from './praat-fixtures.ts';

/** praatPitch's frame loop and path, with the analyser's early exits on or off. */
function track(x: Float64Array, fs: number, params: Partial<PitchParams>, earlyExits: boolean) {
  const a = new PitchFrameAnalyser(fs, params);
  a.earlyExits = earlyExits;
  const dt = a.params.timeStep;
  const grid = shortTermGrid(x.length, fs, a.windowDuration, dt);
  const mc = a.maxCandidates;
  const n = grid.nFrames;
  const c: PitchCandidates = {
    nFrames: n,
    maxCandidates: mc,
    count: new Uint8Array(n),
    frequency: new Float64Array(n * mc),
    strength: new Float64Array(n * mc),
    intensity: new Float64Array(n),
  };
  const peak = globalPeakOf(x);
  const dx = 1 / fs;
  for (let k = 0; k < n; k++) {
    // As pitchCandidates (Praat's leftSample, 0-based).
    const left0 = Math.floor((grid.t1 + k * dt - 0.5 * dx) / dx + 1) - 1;
    c.count[k] = a.analyse(x, left0, peak, c.frequency, c.strength, k * mc);
    c.intensity[k] = a.lastIntensity;
  }
  const scores = new PathScores(a.params, a.ceiling);
  const choice = findPath(c, scores);
  const f0 = new Float64Array(n);
  const strength = new Float64Array(n);
  let candidates = 0;
  let above = 0;
  for (let k = 0; k < n; k++) {
    candidates += c.count[k];
    for (let i = 1; i < c.count[k]; i++) if (c.frequency[k * mc + i] >= 1.1 * a.ceiling) above++;
    const f = c.frequency[k * mc + choice[k]];
    if (scores.voiced(f)) {
      f0[k] = f;
      strength[k] = c.strength[k * mc + choice[k]];
    }
  }
  const quiet = c.intensity.filter((v) => v > 0 && v < a.quietIntensity).length;
  // Candidates >= 1.1 ceiling: their Brent bracket is above the ceiling, so they are not refined.
  return { f0, strength, candidates, quiet, above };
}

// The early exits (no autocorrelation for quiet frames, no refinement of candidates whose Brent
// bracket lies above the ceiling) are proved not to change the path finder's choice; here the
// tracks with and without them are compared bit for bit.
describe('exact early exits of the pitch analysis', () => {
  const cases: [string, Partial<PitchParams>][] = [
    ['laugh_real_korymath_justforlaughs__example_audio', LAUGH_PITCH_RANGE],
    ['laugh_real_ss13_tg__manlaugh1', LAUGH_PITCH_RANGE],
    ['laugh_cross_48k', LAUGH_PITCH_RANGE],
    ['laugh_corpus_0', LAUGH_PITCH_RANGE],
    ['noise_bursts_44k', {}],
    ['speech_44k', {}],
  ];
  let skipped = 0;
  let quiet = 0;
  let above = 0;
  for (const [name, params] of cases) {
    const fx = loadFixture(name);
    const x = fixtureSamples(fx);
    if (typeof x === 'string') {
      failUnreadable(name, x);
      continue;
    }
    it(`${name}: the same F0 and strength with and without them`, () => {
      const fast = track(x, fx.fs, params, true);
      const full = track(x, fx.fs, params, false);
      expect(fast.f0).toEqual(full.f0);
      expect(fast.strength).toEqual(full.strength);
      const p = praatPitch(x, fx.fs, params);
      expect(p.f0).toEqual(fast.f0);
      skipped += full.candidates - fast.candidates;
      quiet += fast.quiet;
      above += fast.above;
    });
  }
  it('they do fire on these cases (the comparison is not vacuous)', () => {
    expect(quiet).toBeGreaterThan(500);
    expect(skipped).toBeGreaterThan(1000);
    expect(above).toBeGreaterThan(100);
  });
});

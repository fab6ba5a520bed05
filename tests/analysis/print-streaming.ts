/**
 * Streaming vs offline agreement by look-ahead: `npx tsx tests/analysis/print-streaming.ts`.
 * Share of frames (all fixtures with audio) whose streamed F0 equals the offline one, with the
 * offline global peak (fixed) and with the live default (running peak).
 */
import { LAUGH_PITCH_RANGE } from '../../src/analysis/laugh-pitch-range.ts';
import { globalPeakOf, praatPitch } from '../../src/analysis/praat-pitch.ts';
import { type StreamFrame, StreamingAnalyser } from '../../src/analysis/streaming.ts';
import { fixtureNames, fixtureSamples, loadFixture } from './praat-fixtures.ts';

const cases = fixtureNames()
  .map((n) => ({ fx: loadFixture(n), x: fixtureSamples(loadFixture(n)) }))
  .filter((c): c is { fx: ReturnType<typeof loadFixture>; x: Float64Array } => typeof c.x !== 'string');
for (const running of [false, true])
  for (const lag of [0, 1, 2, 3, 5, 10, 20]) {
    let same = 0;
    let total = 0;
    for (const { fx, x } of cases) {
      // The streaming analyser's default range is the laughter range.
      const p = praatPitch(x, fx.fs, LAUGH_PITCH_RANGE);
      const s = new StreamingAnalyser(fx.fs, {
        lag,
        phase: p.t1,
        globalPeak: running ? undefined : globalPeakOf(x),
      });
      const frames: StreamFrame[] = [];
      for (let i = 0; i < x.length; i += 128) frames.push(...s.push(x.subarray(i, i + 128)));
      frames.push(...s.flush());
      for (let k = 0; k < p.nFrames; k++) {
        total++;
        if (frames[k].f0 === p.f0[k]) same++;
      }
    }
    const latency = new StreamingAnalyser(44100, { lag }).latencySeconds * 1000;
    console.log(
      `${running ? 'running peak' : 'offline peak'}  lag ${String(lag).padStart(2)} (${latency.toFixed(1)} ms at 44.1 kHz): ` +
        `${((100 * same) / total).toFixed(2)} % of ${total} frames equal to offline`,
    );
  }

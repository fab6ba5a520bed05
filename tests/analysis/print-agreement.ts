/** Prints the Praat agreement table of every fixture: `npx tsx tests/analysis/print-agreement.ts`. */
import { praatPitch } from '../../src/analysis/praat-pitch.ts';
import { praatIntensity } from '../../src/analysis/praat-intensity.ts';
import { agreement, fixtureNames, fixtureRange, fixtureSamples, loadFixture } from './praat-fixtures.ts';
console.log(
  '| fixture | fs | ceiling | frames | voiced both | voicing agreement | median rel F0 | p99 | max rel F0 | max dB diff |',
);
console.log('|---|---|---|---|---|---|---|---|---|---|');
for (const name of fixtureNames()) {
  const fx = loadFixture(name);
  const x = fixtureSamples(fx);
  if (typeof x === 'string') {
    console.log(name, 'SKIP');
    continue;
  }
  const p = praatPitch(x, fx.fs, fixtureRange(fx));
  const it = praatIntensity(x, fx.fs);
  const a = agreement(fx.pitch.f0, p.f0, fx.intensity.db, it.db);
  const ok =
    p.nFrames === fx.pitch.nFrames &&
    Math.abs(p.t1 - fx.pitch.t1) < 1e-12 &&
    it.nFrames === fx.intensity.nFrames;
  console.log(
    `| ${name} | ${fx.fs} | ${fixtureRange(fx).pitchCeiling} | ${p.nFrames}${ok ? '' : ' MISMATCH'} | ${a.voicedBoth} | ${(100 * a.voicingAgreement).toFixed(1)} % | ${a.medianRelF0.toExponential(1)} | ${a.p99RelF0.toExponential(1)} | ${a.maxRelF0.toExponential(1)} | ${a.maxDbDiff.toExponential(1)} |`,
  );
}

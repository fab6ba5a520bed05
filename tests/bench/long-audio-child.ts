/**
 * One measurement for long-audio.bench.ts, in its own process so its peak RSS is its own:
 * `<mode> <file.wav>` prints {seconds, maxRssMb, voiced} as JSON.
 *   whole         readAudioFile + analyseAudioParallel (the whole-file path)
 *   blocks        analyseWavFile in blocks, mono not kept
 *   analyze       `npm run analyze` as a user runs it (blocks for a long WAV, then the transcription)
 *   analyze-whole the same steps on the whole-file path
 */
import { analyseWavFile, wavBlockInfo } from '../../src/analysis/node/analyse-wav-file.ts';
import { analyseAudioParallel, closeSharedPitchPools } from '../../src/analysis/node/parallel-analysis.ts';
import { readAudioFile } from '../../src/analysis/node/read-audio-file.ts';
import { main, transcribeAnalysis } from '../../src/cli/analyze.ts';

const [mode, file] = process.argv.slice(2);
const t0 = performance.now();
let voiced = 0;
const count = (f: Float64Array) => f.reduce((n, v) => n + (v > 0 ? 1 : 0), 0);
if (mode === 'whole' || mode === 'analyze-whole') {
  const audio = readAudioFile(file);
  const a = await analyseAudioParallel(audio, { source: file });
  voiced = count(a.features.pitchHz);
  if (mode === 'analyze-whole') await transcribeAnalysis(audio, a, file);
} else if (mode === 'blocks') {
  const info = wavBlockInfo(file);
  if (!info) throw new Error(`${file}: not a WAV for block reading`);
  voiced = count(analyseWavFile(file, info, { source: file, keepMono: false }).analysis.features.pitchHz);
} else if (mode === 'analyze') {
  const log = console.log;
  console.log = () => {};
  const code = await main([file]);
  console.log = log;
  if (code !== 0) throw new Error(`analyze exited ${code}`);
} else throw new Error(`unknown mode ${mode}`);
await closeSharedPitchPools();
const seconds = (performance.now() - t0) / 1000;
console.log(JSON.stringify({ seconds, maxRssMb: process.resourceUsage().maxRSS / 1024, voiced }));

/**
 * Audio analysis speed: Praat pitch + intensity of 60 s of 44.1 kHz laughter-like audio in Node,
 * as a real-time factor and side by side with praat-parselmouth (Praat 6.1.38's native code) on the
 * same WAV file in the same run. The Python venv (.venv, git-ignored) is created and
 * praat-parselmouth pip-installed when missing; if that fails the baseline is skipped and said so.
 * Also: the streaming analyser's throughput and its latency (computed, see streaming.ts).
 */
import { execFileSync } from 'node:child_process';
import { mkdirSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { praatIntensity } from '../../src/analysis/praat-intensity.ts';
import { praatPitch } from '../../src/analysis/praat-pitch.ts';
import { StreamingAnalyser } from '../../src/analysis/streaming.ts';
import { Rng } from '../../src/core/prng.ts';
import { encodeWav } from '../../src/formats/wav.ts';
import { type Bench, type BenchFigure, timeIt } from './bench-api.ts';
import { VENV_PYTHON as PY, ensurePythonModules } from './python-env.ts';

/** Laughter-like audio: 4.5 Hz bursts of a gliding harmonic complex (F0 180-420 Hz), breathy noise between. */
function laughAudio(fs: number, seconds: number, seed = 1): Float32Array {
  const rng = new Rng(seed);
  const n = Math.round(fs * seconds);
  const x = new Float32Array(n);
  let phase = 0;
  for (let i = 0; i < n; i++) {
    const t = i / fs;
    const bout = Math.floor(t / 3);
    const f0 = 180 + 240 * (0.5 + 0.5 * Math.sin(bout * 1.7)) * (1 - 0.3 * ((t % 3) / 3));
    phase += (2 * Math.PI * f0) / fs;
    const pulse = Math.max(0, Math.sin(2 * Math.PI * 4.5 * t));
    const voiced = t % 3 < 2.2 ? pulse * pulse : 0;
    let s = 0;
    for (let h = 1; h <= 8; h++) s += Math.sin(h * phase) / h;
    x[i] = 0.25 * voiced * s + (0.02 + 0.05 * (1 - voiced)) * rng.normal() * 0.3;
  }
  return x;
}

const PRAAT_TIMER = `
import sys, time, parselmouth
snd = parselmouth.Sound(sys.argv[1])
best_p = best_i = 1e9
for _ in range(int(sys.argv[2])):
    t0 = time.perf_counter(); p = snd.to_pitch_ac(time_step=0.008, pitch_floor=75, pitch_ceiling=600)
    t1 = time.perf_counter(); it = snd.to_intensity(minimum_pitch=100, time_step=0.008, subtract_mean=True)
    t2 = time.perf_counter(); best_p = min(best_p, t1 - t0); best_i = min(best_i, t2 - t1)
print(best_p, best_i)
`;

const bench: Bench = async ({ quick }) => {
  const fs = 44100;
  const seconds = quick ? 10 : 60;
  const repeat = quick ? 1 : 5;
  const audio = laughAudio(fs, seconds);
  const dir = join(tmpdir(), 'laughmotion-bench');
  mkdirSync(dir, { recursive: true });
  const wav = join(dir, `laugh-${seconds}s.wav`);
  writeFileSync(wav, encodeWav({ sampleRate: fs, channels: [audio] }, { bitDepth: '32f' }));
  const x = Float64Array.from(audio);

  // Node and Praat are timed alternately, best of `repeat` each, so that a busy machine (other
  // processes on the same cores) affects both alike.
  let baseline: { pitch: number; intensity: number } | null = null;
  let note = '';
  const problem = ensurePythonModules('parselmouth', ['praat-parselmouth', 'numpy']);
  if (problem !== null) note = `parselmouth baseline skipped: ${problem}`;
  let pitch = await timeIt(() => praatPitch(x, fs), 1);
  let intensity = await timeIt(() => praatIntensity(x, fs), 1);
  for (let r = 0; r < repeat; r++) {
    if (r > 0) {
      const p = await timeIt(() => praatPitch(x, fs), 1);
      if (p.seconds < pitch.seconds) pitch = p;
      const i = await timeIt(() => praatIntensity(x, fs), 1);
      if (i.seconds < intensity.seconds) intensity = i;
    }
    if (problem === null) {
      const out = execFileSync(PY, ['-c', PRAAT_TIMER, wav, '1'], { encoding: 'utf8' }).trim().split(/\s+/);
      const b = { pitch: Number(out[0]), intensity: Number(out[1]) };
      baseline =
        baseline === null
          ? b
          : {
              pitch: Math.min(baseline.pitch, b.pitch),
              intensity: Math.min(baseline.intensity, b.intensity),
            };
    }
  }
  const total = pitch.seconds + intensity.seconds;

  const stream = await timeIt(() => {
    const s = new StreamingAnalyser(fs);
    let frames = 0;
    for (let i = 0; i < x.length; i += 128) frames += s.push(x.subarray(i, i + 128)).length;
    return frames + s.flush().length;
  }, 1);

  const voiced = pitch.result.f0.filter((f) => f > 0).length / pitch.result.nFrames;
  const figs: BenchFigure[] = [
    {
      id: 'analysis.offline.seconds',
      label: `pitch + intensity of ${seconds} s of 44.1 kHz audio (Node)`,
      value: total,
      unit: 's',
      better: 'lower',
      ...(baseline
        ? { baseline: { label: 'praat-parselmouth', value: baseline.pitch + baseline.intensity } }
        : {}),
      note: note || `voiced share ${(100 * voiced).toFixed(1)} %; best of ${repeat}`,
    },
    {
      id: 'analysis.pitch.seconds',
      label: `To Pitch (ac) of ${seconds} s`,
      value: pitch.seconds,
      unit: 's',
      better: 'lower',
      ...(baseline ? { baseline: { label: 'praat-parselmouth', value: baseline.pitch } } : {}),
    },
    {
      id: 'analysis.intensity.seconds',
      label: `To Intensity of ${seconds} s`,
      value: intensity.seconds,
      unit: 's',
      better: 'lower',
      ...(baseline ? { baseline: { label: 'praat-parselmouth', value: baseline.intensity } } : {}),
    },
    {
      id: 'analysis.offline.realtime',
      label: 'offline analysis real-time factor (audio s per compute s)',
      value: seconds / total,
      unit: 'x',
      better: 'higher',
    },
    {
      id: 'analysis.streaming.realtime',
      label: 'streaming analyser real-time factor (128-sample blocks)',
      value: seconds / stream.seconds,
      unit: 'x',
      better: 'higher',
    },
    {
      id: 'analysis.live.latency.ms',
      label: 'live latency: frame sound -> final features (lag 3, 44.1 kHz, + up to 2.9 ms quantum)',
      value: new StreamingAnalyser(fs).latencySeconds * 1000,
      unit: 'ms',
      better: 'lower',
    },
  ];
  return figs;
};
export default bench;

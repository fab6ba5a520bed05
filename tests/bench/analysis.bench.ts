/**
 * Audio analysis speed: Praat pitch + intensity of 60 s of 44.1 kHz laughter-like audio in Node,
 * as a real-time factor and side by side with praat-parselmouth (Praat 6.1.38's native code, which
 * runs the pitch frames on all cores) on the same WAV file in the same run, both with the settings
 * the product uses (pitch range 75-1000 Hz, laugh-pitch-range.ts; time step 8 ms). The same for the
 * real laughs of ../shared/real-laughs (when present), whose pauses the analysis skips exactly.
 * The Python venv (.venv, git-ignored) is created and praat-parselmouth pip-installed when missing;
 * if that fails the baseline is skipped and said so.
 * The parallel offline path (src/analysis/node/parallel-analysis.ts, 2 threads: this one and one
 * worker, as Praat uses both cores) is timed as a whole analyseAudioParallel call, in the same
 * alternation; its worker start-up is timed apart (the pool is persistent).
 * Also: the streaming analyser's throughput and its latency (computed, see streaming.ts).
 */
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readdirSync, writeFileSync } from 'node:fs';
import { cpus, tmpdir } from 'node:os';
import { join } from 'node:path';
import { analyseAudio, mixToMono64 } from '../../src/analysis/features.ts';
import {
  LAUGH_PITCH_CEILING,
  LAUGH_PITCH_FLOOR,
  LAUGH_PITCH_RANGE,
} from '../../src/analysis/laugh-pitch-range.ts';
import {
  analyseAudioParallel,
  closeSharedPitchPools,
  sharedPitchPool,
} from '../../src/analysis/node/parallel-analysis.ts';
import { readAudioFile } from '../../src/analysis/node/read-audio-file.ts';
import { praatIntensity } from '../../src/analysis/praat-intensity.ts';
import { praatPitch } from '../../src/analysis/praat-pitch.ts';
import { StreamingAnalyser } from '../../src/analysis/streaming.ts';
import { Rng } from '../../src/core/prng.ts';
import { encodeWav } from '../../src/formats/wav.ts';
import type { AudioData } from '../../src/core/types.ts';
import { type Bench, type BenchFigure, timeIt } from './bench-api.ts';
import { VENV_PYTHON as PY, REPO, ensurePythonModules } from './python-env.ts';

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

// argv: wav, repeats, floor, ceiling. Best of the repeats, per analysis; also the process CPU time
// of the best pitch run (Praat's pitch uses all cores, so CPU >= wall there).
const PRAAT_TIMER = `
import sys, time, parselmouth
snd = parselmouth.Sound(sys.argv[1])
lo, hi = float(sys.argv[3]), float(sys.argv[4])
best_p = best_i = best_c = 1e9
for _ in range(int(sys.argv[2])):
    c0 = time.process_time()
    t0 = time.perf_counter(); p = snd.to_pitch_ac(time_step=0.008, pitch_floor=lo, pitch_ceiling=hi)
    t1 = time.perf_counter(); c1 = time.process_time()
    it = snd.to_intensity(minimum_pitch=100, time_step=0.008, subtract_mean=True)
    t2 = time.perf_counter()
    if t1 - t0 < best_p: best_p, best_c = t1 - t0, c1 - c0
    best_i = min(best_i, t2 - t1)
print(best_p, best_i, best_c)
`;

function praatTimes(wav: string, repeat: number): { pitch: number; intensity: number; pitchCpu: number } {
  const args = [
    '-c',
    PRAAT_TIMER,
    wav,
    String(repeat),
    String(LAUGH_PITCH_FLOOR),
    String(LAUGH_PITCH_CEILING),
  ];
  const out = execFileSync(PY, args, { encoding: 'utf8' }).trim().split(/\s+/);
  return { pitch: Number(out[0]), intensity: Number(out[1]), pitchCpu: Number(out[2]) };
}

/** Node's pitch + intensity time of x (best of `repeat`), and the pitch's mean CPU seconds per run. */
async function nodeTimes(x: Float64Array, fs: number, repeat: number) {
  const c0 = process.cpuUsage();
  const pitch = await timeIt(() => praatPitch(x, fs, LAUGH_PITCH_RANGE), repeat);
  const c = process.cpuUsage(c0);
  const intensity = await timeIt(() => praatIntensity(x, fs), repeat);
  return { pitch, intensity, pitchCpu: (c.user + c.system) / 1e6 / repeat };
}

const PARALLEL_THREADS = 2;

/** Wall time of one whole analyseAudioParallel call (2 threads) and of analyseAudio on the same audio. */
async function wholeTimes(audio: AudioData) {
  const parallel = await timeIt(() => analyseAudioParallel(audio, { threads: PARALLEL_THREADS }), 1);
  const single = await timeIt(() => analyseAudio(audio), 1);
  return { parallel: parallel.seconds, single: single.seconds };
}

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
  let baseline: { pitch: number; intensity: number; pitchCpu: number } | null = null;
  let note = '';
  const problem = ensurePythonModules('parselmouth', ['praat-parselmouth', 'numpy']);
  if (problem !== null) note = `parselmouth baseline skipped: ${problem}`;
  const t0 = performance.now();
  await sharedPitchPool(PARALLEL_THREADS - 1).ready();
  const poolStartup = (performance.now() - t0) / 1000;
  const whole: AudioData = { sampleRate: fs, channels: [audio] };
  // Warm-up (JIT) on the first 2 s, so that --quick's single run is not a cold start.
  await nodeTimes(x.subarray(0, 2 * fs), fs, 1);
  await wholeTimes({ sampleRate: fs, channels: [audio.subarray(0, 2 * fs)] });
  let { pitch, intensity, pitchCpu } = await nodeTimes(x, fs, 1);
  let par = await wholeTimes(whole);
  for (let r = 0; r < repeat; r++) {
    if (r > 0) {
      const w = await wholeTimes(whole);
      par = { parallel: Math.min(par.parallel, w.parallel), single: Math.min(par.single, w.single) };
      const t = await nodeTimes(x, fs, 1);
      if (t.pitch.seconds < pitch.seconds) {
        pitch = t.pitch;
        pitchCpu = t.pitchCpu;
      }
      if (t.intensity.seconds < intensity.seconds) intensity = t.intensity;
    }
    if (problem === null) {
      const b = praatTimes(wav, 1);
      baseline =
        baseline === null
          ? b
          : {
              pitch: Math.min(baseline.pitch, b.pitch),
              intensity: Math.min(baseline.intensity, b.intensity),
              pitchCpu: b.pitch < baseline.pitch ? b.pitchCpu : baseline.pitchCpu,
            };
    }
  }
  const total = pitch.seconds + intensity.seconds;

  // The real laughs, each decoded once (Ogg by sox) to a float WAV that both sides read.
  const realDir = join(REPO, '../shared/real-laughs');
  let real: {
    seconds: number;
    node: number;
    parallel: number;
    praat: number | null;
    files: number;
  } | null = null;
  if (existsSync(realDir)) {
    real = { seconds: 0, node: 0, parallel: 0, praat: problem === null ? 0 : null, files: 0 };
    for (const f of readdirSync(realDir)
      .filter((n) => /\.(wav|ogg)$/.test(n))
      .sort()) {
      let audio: ReturnType<typeof readAudioFile>;
      try {
        audio = readAudioFile(join(realDir, f));
      } catch {
        continue; // e.g. no sox for the Ogg files
      }
      const xr = mixToMono64(audio);
      const w = join(dir, `${f}.wav`);
      writeFileSync(
        w,
        encodeWav({ sampleRate: audio.sampleRate, channels: [Float32Array.from(xr)] }, { bitDepth: '32f' }),
      );
      const t = await nodeTimes(xr, audio.sampleRate, repeat);
      real.node += t.pitch.seconds + t.intensity.seconds;
      let bestPar = Number.POSITIVE_INFINITY;
      for (let r = 0; r < repeat; r++) bestPar = Math.min(bestPar, (await wholeTimes(audio)).parallel);
      real.parallel += bestPar;
      if (real.praat !== null) {
        const b = praatTimes(w, repeat);
        real.praat += b.pitch + b.intensity;
      }
      real.seconds += xr.length / audio.sampleRate;
      real.files++;
    }
    if (real.files === 0) real = null;
  }

  const stream = await timeIt(
    () => {
      const s = new StreamingAnalyser(fs); // laughter range by default
      let frames = 0;
      for (let i = 0; i < x.length; i += 128) frames += s.push(x.subarray(i, i + 128)).length;
      return frames + s.flush().length;
    },
    Math.min(repeat, 3),
  );

  const voiced = pitch.result.f0.filter((f) => f > 0).length / pitch.result.nFrames;
  const range = `${LAUGH_PITCH_FLOOR}-${LAUGH_PITCH_CEILING} Hz`;
  const figs: BenchFigure[] = [
    {
      id: 'analysis.offline.seconds',
      label: `pitch (${range}) + intensity of ${seconds} s of 44.1 kHz audio (Node)`,
      value: total,
      unit: 's',
      better: 'lower',
      ...(baseline
        ? { baseline: { label: 'praat-parselmouth', value: baseline.pitch + baseline.intensity } }
        : {}),
      note:
        note || `voiced share ${(100 * voiced).toFixed(1)} %; best of ${repeat}; Node and Praat alternate`,
    },
    {
      id: 'analysis.pitch.seconds',
      label: `To Pitch (ac) of ${seconds} s (${range})`,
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
    ...(baseline
      ? [
          {
            id: 'analysis.pitch.praat-cpu-seconds',
            label: `To Pitch (ac) of ${seconds} s, CPU time: Node (one thread) vs Praat (all cores)`,
            value: pitchCpu,
            unit: 's',
            better: 'lower' as const,
            baseline: { label: 'praat-parselmouth CPU', value: baseline.pitchCpu },
            note: `Praat's pitch wall time is ${(baseline.pitch * 1000).toFixed(0)} ms on ${cpus().length} cores`,
          },
          {
            id: 'analysis.offline.ratio-to-praat',
            label: `offline pitch + intensity time / praat-parselmouth's (aim <= 2)`,
            value: total / (baseline.pitch + baseline.intensity),
            unit: 'x',
            better: 'lower' as const,
          },
        ]
      : []),
    {
      id: 'analysis.offline.realtime',
      label: 'offline analysis real-time factor (audio s per compute s)',
      value: seconds / total,
      unit: 'x',
      better: 'higher',
    },
    ...(real
      ? [
          {
            id: 'analysis.real-laughs.seconds',
            label: `pitch + intensity of the ${real.files} real laughs (${real.seconds.toFixed(1)} s, 32-48 kHz)`,
            value: real.node,
            unit: 's',
            better: 'lower' as const,
            ...(real.praat !== null ? { baseline: { label: 'praat-parselmouth', value: real.praat } } : {}),
            note: `real-time factor ${(real.seconds / real.node).toFixed(0)}x; best of ${repeat} per file`,
          },
        ]
      : []),
    {
      id: 'analysis.parallel.offline.seconds',
      label: `analyseAudioParallel (${PARALLEL_THREADS} threads), whole call, ${seconds} s of 44.1 kHz audio`,
      value: par.parallel,
      unit: 's',
      better: 'lower',
      ...(baseline
        ? { baseline: { label: 'praat-parselmouth', value: baseline.pitch + baseline.intensity } }
        : {}),
      note: `single-thread analyseAudio, whole call: ${par.single.toFixed(3)} s (speed-up ${(par.single / par.parallel).toFixed(2)}x); best of ${repeat}`,
    },
    ...(baseline
      ? [
          {
            id: 'analysis.parallel.ratio-to-praat',
            label: `parallel (${PARALLEL_THREADS} threads) offline time / praat-parselmouth's (aim <= 2)`,
            value: par.parallel / (baseline.pitch + baseline.intensity),
            unit: 'x',
            better: 'lower' as const,
          },
        ]
      : []),
    {
      id: 'analysis.parallel.realtime',
      label: `parallel (${PARALLEL_THREADS} threads) offline real-time factor (audio s per compute s)`,
      value: seconds / par.parallel,
      unit: 'x',
      better: 'higher',
    },
    {
      id: 'analysis.parallel.pool-startup.ms',
      label: `start-up of the persistent pitch worker pool (${PARALLEL_THREADS - 1} worker, tsx boot), once per process`,
      value: poolStartup * 1000,
      unit: 'ms',
      better: 'lower',
    },
    ...(real
      ? [
          {
            id: 'analysis.parallel.real-laughs.seconds',
            label: `analyseAudioParallel (${PARALLEL_THREADS} threads) of the ${real.files} real laughs (${real.seconds.toFixed(1)} s)`,
            value: real.parallel,
            unit: 's',
            better: 'lower' as const,
            ...(real.praat !== null ? { baseline: { label: 'praat-parselmouth', value: real.praat } } : {}),
            note: `real-time factor ${(real.seconds / real.parallel).toFixed(0)}x; whole calls (files under 1 s stay on one thread)`,
          },
        ]
      : []),
    {
      id: 'analysis.streaming.realtime',
      label: `streaming analyser real-time factor (128-sample blocks, best of ${Math.min(repeat, 3)})`,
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
  await closeSharedPitchPools();
  return figs;
};
export default bench;

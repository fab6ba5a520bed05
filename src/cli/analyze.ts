/**
 * npm run analyze -- <audio file> [--out <file.json | file.TextGrid>]
 *
 * Praat pitch and intensity of any audio file (WAV in-process; Ogg/MP3/... through sox or ffmpeg),
 * prints a summary (duration, voiced share, median pitch) and writes the tracks as JSON: the motion
 * grid (t = k / 125 s, the features every model uses) and Praat's own frame grids.
 *
 * Transcription hook: when src/transcription/cli-hook.ts exists and exports
 * `transcribeForCli: CliTranscriber`, its summary lines are printed too and `--out x.TextGrid`
 * writes its TextGrid. Without it, TextGrid output is an error that says so.
 */
import { existsSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import type { AudioAnalysis } from '../analysis/features.ts';
import { analyseAudioParallel } from '../analysis/node/parallel-analysis.ts';
import { readAudioFile } from '../analysis/node/read-audio-file.ts';
import { FormatError } from '../core/errors.ts';
import type { AudioData } from '../core/types.ts';

/** What the transcription part plugs in (src/transcription/cli-hook.ts, export `transcribeForCli`). */
export interface CliTranscription {
  /** Extra summary lines, e.g. phone counts by intensity. */
  summary: string[];
  /** The transcription as a Praat TextGrid (text). */
  textGrid(): string;
}
export type CliTranscriber = (
  audio: AudioData,
  analysis: AudioAnalysis,
  file: string,
) => Promise<CliTranscription>;

// .ts from the sources (tsx), .js from dist/ (the npm package).
const HOOK = join(
  dirname(fileURLToPath(import.meta.url)),
  `../transcription/cli-hook${import.meta.url.endsWith('.ts') ? '.ts' : '.js'}`,
);

async function loadTranscriber(): Promise<CliTranscriber | null> {
  if (!existsSync(HOOK)) return null;
  const mod = (await import(HOOK)) as { transcribeForCli?: CliTranscriber };
  return mod.transcribeForCli ?? null;
}

/** Summary figures of an analysis. */
export function summarise(a: AudioAnalysis): {
  duration: number;
  voicedShare: number;
  medianPitchHz: number | null;
} {
  const f = a.features.pitchHz;
  const v = Array.from(f)
    .filter((x) => x > 0)
    .sort((p, q) => p - q);
  return {
    duration: a.duration,
    voicedShare: f.length ? v.length / f.length : 0,
    medianPitchHz: v.length ? v[Math.floor(v.length / 2)] : null,
  };
}

/** The JSON written by --out x.json. Unvoiced pitch is 0. */
export function analysisJson(file: string, a: AudioAnalysis): object {
  const { features: f, pitch: p, intensity: it } = a;
  const times = (n: number, t1: number, dt: number) => Array.from({ length: n }, (_, k) => t1 + k * dt);
  return {
    file,
    sampleRate: a.sampleRate,
    duration: a.duration,
    unvoiced: 0,
    summary: summarise(a),
    motionGrid: {
      fps: f.fps,
      time: times(f.pitchHz.length, 0, 1 / f.fps),
      pitchHz: Array.from(f.pitchHz),
      energyDb: Array.from(f.energyDb),
    },
    praat: {
      pitch: {
        t1: p.t1,
        dt: p.dt,
        nFrames: p.nFrames,
        time: times(p.nFrames, p.t1, p.dt),
        f0: Array.from(p.f0),
        strength: Array.from(p.strength),
      },
      intensity: {
        t1: it.t1,
        dt: it.dt,
        nFrames: it.nFrames,
        time: times(it.nFrames, it.t1, it.dt),
        db: Array.from(it.db),
      },
      settings:
        'To Pitch (ac): floor 75, ceiling 600, 15 candidates, defaults; To Intensity: min pitch 100, subtract mean',
    },
  };
}

function usage(): never {
  console.error('usage: npm run analyze -- <audio file> [--out <file.json | file.TextGrid>]');
  process.exit(2);
}

export async function main(argv: string[]): Promise<number> {
  let file: string | undefined;
  let out: string | undefined;
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === '--out') out = argv[++i] ?? usage();
    else if (argv[i] === '--help' || argv[i] === '-h') usage();
    else if (file === undefined) file = argv[i];
    else usage();
  }
  if (file === undefined) usage();
  if (out !== undefined && !/\.(json|textgrid)$/i.test(out)) {
    console.error(`--out ${out}: expected a .json or .TextGrid file name`);
    return 2;
  }
  try {
    const audio = readAudioFile(file, (w) => console.warn(`warning: ${w}`));
    const t0 = performance.now();
    // Frames in parallel on every core, as Praat does; the same result as analyseAudio bit for bit.
    const a = await analyseAudioParallel(audio, { source: file });
    const seconds = (performance.now() - t0) / 1000;
    const s = summarise(a);
    console.log(`${file}: ${audio.sampleRate} Hz, ${audio.channels.length} channel(s)`);
    console.log(`  duration      ${s.duration.toFixed(3)} s (analysed in ${seconds.toFixed(2)} s)`);
    console.log(
      `  voiced share  ${(100 * s.voicedShare).toFixed(1)} % of ${a.features.pitchHz.length} frames at ${a.features.fps} fps`,
    );
    console.log(
      `  median pitch  ${s.medianPitchHz === null ? 'none (no voiced frame)' : `${s.medianPitchHz.toFixed(1)} Hz`}`,
    );
    const transcriber = await loadTranscriber();
    const transcription = transcriber ? await transcriber(audio, a, file) : null;
    for (const line of transcription?.summary ?? []) console.log(`  ${line}`);
    if (out !== undefined) {
      if (/\.textgrid$/i.test(out)) {
        if (transcription === null) {
          console.error(
            `${out}: TextGrid output needs the transcription (src/transcription/cli-hook.ts), which is not available`,
          );
          return 1;
        }
        writeFileSync(out, transcription.textGrid());
      } else writeFileSync(out, `${JSON.stringify(analysisJson(file, a))}\n`);
      console.log(`  wrote ${out}`);
    }
    return 0;
  } catch (e) {
    if (e instanceof FormatError) {
      console.error(`error: ${e.message}`);
      return 1;
    }
    throw e;
  }
}

if (process.argv[1] && fileURLToPath(import.meta.url) === process.argv[1]) {
  main(process.argv.slice(2)).then((code) => process.exit(code));
}

/**
 * npm run analyze -- <audio file> [--out <file.json | file.TextGrid>]
 *
 * Praat pitch and intensity of any audio file (WAV in-process; Ogg/MP3/... through sox or ffmpeg),
 * prints a summary (duration, voiced share, median pitch), transcribes it with the shipped phone
 * model (models/phones.onnx, reusing the analysis' signal and features), and writes the tracks and
 * the phones with their confidence as JSON (the motion grid, t = k / 125 s, Praat's own frame grids,
 * the settings really used) or the phones as a TextGrid.
 */
import { writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';
import { type AnalysisCheck, analysisRecordOf, checkAnalysisRecord } from '../analysis/analysis-record.ts';
import type { AudioAnalysis } from '../analysis/features.ts';
import { analyseWavFile, wavBlockInfo } from '../analysis/node/analyse-wav-file.ts';
import { analyseAudioParallel } from '../analysis/node/parallel-analysis.ts';
import { readAudioFile } from '../analysis/node/read-audio-file.ts';
import { FormatError } from '../core/errors.ts';
import { PHONES } from '../core/phonemes.ts';
import type { AudioData } from '../core/types.ts';
import { writeLaughTextGrid } from '../formats/laugh-textgrid.ts';
import { phoneAnalysisRecord } from '../transcription/frame-features.ts';
import { laughStatistics } from '../transcription/laugh-statistics.ts';
import {
  DEFAULT_MODEL_PATH,
  loadPhoneModelFile,
  sidecarPathOf,
} from '../transcription/node/load-model-file.ts';
import {
  lowConfidenceStretches,
  type TranscriptionDetail,
  transcribeDetailed,
} from '../transcription/transcribe.ts';

/** WAV files at least this long (s) are analysed in blocks from disk (bounded memory, one thread). */
const STREAM_SECONDS = 60;

/** A transcription and how the model's recorded analysis settings compare with the analysis'. */
export interface AnalysisTranscription {
  detail: TranscriptionDetail;
  modelCheck: AnalysisCheck;
}

/**
 * The automatic transcription of an analysed recording with the shipped model. The model's recorded
 * settings are checked against the settings this analysis really used (a difference is printed).
 */
export async function transcribeAnalysis(
  audio: AudioData,
  analysis: AudioAnalysis,
  file: string,
  modelPath = DEFAULT_MODEL_PATH,
): Promise<AnalysisTranscription> {
  const model = await loadPhoneModelFile(modelPath, { onWarning: () => {} });
  const modelCheck = checkAnalysisRecord(
    model.sidecar.analysis,
    { ...phoneAnalysisRecord(), ...analysisRecordOf(analysis.settings, analysis.features.fps) },
    sidecarPathOf(modelPath),
    'analysis',
    'retrain it (npm run train:phones)',
  );
  if (modelCheck.status === 'differs') console.warn(`warning: ${modelCheck.message}`);
  try {
    return { detail: await transcribeDetailed(audio, model, { analysis, name: file }), modelCheck };
  } finally {
    await model.classifier.release();
  }
}

/** Summary lines of a transcription: phone counts by intensity, syllable rate, confidence. */
function transcriptionSummary(d: TranscriptionDetail): string[] {
  const segs = d.segments;
  const counts = new Map<string, { low: number; high: number }>();
  for (const s of segs) {
    const c = counts.get(s.label) ?? { low: 0, high: 0 };
    if (s.intensity === 'high') c.high++;
    else c.low++;
    counts.set(s.label, c);
  }
  const stats = laughStatistics([segs]);
  const phones = PHONES.filter((p) => counts.has(p) && p !== 'sil')
    .map((p) => {
      const c = counts.get(p) as { low: number; high: number };
      return `${p} ${c.low + c.high} (${c.low} low, ${c.high} high)`;
    })
    .join(', ');
  const nonSil = segs.filter((s) => s.label !== 'sil').length;
  const low = lowConfidenceStretches(d.frameConfidence);
  const lowSeconds = low.reduce((a, s) => a + s.end - s.start, 0);
  const meanConf = d.frameConfidence.reduce((a, v) => a + v, 0) / Math.max(1, d.frameConfidence.length);
  return [
    `phones        ${nonSil} non-silent + ${counts.get('sil')?.low ?? 0} silences (automatic, models/phones.onnx)`,
    `  by phone    ${phones || 'none'}`,
    `  syllables   ${Number.isFinite(stats.syllableRateHz) ? `${stats.syllableRateHz.toFixed(2)} Hz (median vowel-onset interval in bouts)` : 'too few for a rate'}`,
    `  confidence  mean ${meanConf.toFixed(2)}; ${low.length} low-confidence stretch(es) (< 0.5), ${lowSeconds.toFixed(2)} s`,
  ];
}

/** The transcription part of the JSON: each phone with its confidence and class posteriors. */
function transcriptionJson(d: TranscriptionDetail, modelCheck?: AnalysisCheck): object {
  const r4 = (x: number) => Math.round(x * 1e4) / 1e4;
  return {
    model: 'models/phones.onnx',
    ...(modelCheck
      ? { modelAnalysisSettings: { status: modelCheck.status, message: modelCheck.message } }
      : {}),
    phones: d.segments.map((s, i) => {
      const sc = d.scores[i];
      return {
        ...s,
        confidence: r4(sc.confidence),
        minConfidence: r4(sc.minConfidence),
        posterior: Object.fromEntries(Object.entries(sc.posterior).map(([k, v]) => [k, r4(v as number)])),
      };
    }),
    lowConfidence: lowConfidenceStretches(d.frameConfidence).map((x) => ({
      start: r4(x.start),
      end: r4(x.end),
      meanConfidence: r4(x.meanConfidence),
    })),
    lowConfidenceRule: 'frames whose chosen label has posterior < 0.5, at least 5 frames (40 ms) in a row',
  };
}

/** Summary figures of an analysis. */
function summarise(a: AudioAnalysis): {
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

/**
 * The JSON written by --out x.json. Unvoiced pitch is 0. `analysis` records the settings the analysis
 * really used, in the form models record theirs (analysis-record.ts).
 */
export function analysisJson(file: string, a: AudioAnalysis, transcription?: AnalysisTranscription): object {
  const { features: f, pitch: p, intensity: it } = a;
  const times = (n: number, t1: number, dt: number) => Array.from({ length: n }, (_, k) => t1 + k * dt);
  return {
    file,
    sampleRate: a.sampleRate,
    duration: a.duration,
    unvoiced: 0,
    summary: summarise(a),
    analysis: analysisRecordOf(a.settings, a.features.fps),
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
      settings: {
        pitch: { method: 'To Pitch (ac)', ...a.settings.pitch },
        intensity: { method: 'To Intensity', ...a.settings.intensity },
      },
    },
    ...(transcription
      ? { transcription: transcriptionJson(transcription.detail, transcription.modelCheck) }
      : {}),
  };
}

const USAGE = 'usage: npm run analyze -- <audio file> [--out <file.json | file.TextGrid>]';

const OPTIONS = { out: { type: 'string' }, help: { type: 'boolean', short: 'h' } } as const;

export async function main(argv: string[]): Promise<number> {
  let parsed: ReturnType<
    typeof parseArgs<{ args: string[]; options: typeof OPTIONS; allowPositionals: true }>
  >;
  try {
    parsed = parseArgs({ args: argv, options: OPTIONS, allowPositionals: true, strict: true });
  } catch (e) {
    console.error(`analyze: ${(e as Error).message}\n${USAGE}`);
    return 2;
  }
  const { values, positionals } = parsed;
  if (values.help || positionals.length !== 1) {
    (values.help ? console.log : console.error)(USAGE);
    return values.help ? 0 : 2;
  }
  const [file] = positionals;
  const out = values.out;
  if (out !== undefined && !/\.(json|textgrid)$/i.test(out)) {
    console.error(`--out ${out}: expected a .json or .TextGrid file name`);
    return 2;
  }
  try {
    const warn = (w: string) => console.warn(`warning: ${w}`);
    const t0 = performance.now();
    const wav = wavBlockInfo(file);
    let audio: AudioData;
    let a: AudioAnalysis;
    if (wav && wav.frames / wav.sampleRate >= STREAM_SECONDS) {
      // A long WAV is read and analysed in blocks, never decoded whole (the same result); the
      // transcription reads the analysis' mono signal, so no channels are kept (hence none here).
      a = analyseWavFile(file, wav, { source: file, keepMono: true, onWarning: warn }).analysis;
      audio = { sampleRate: wav.sampleRate, channels: [] };
    } else {
      audio = readAudioFile(file, warn);
      // Frames in parallel on every core, as Praat does; the same result as analyseAudio bit for bit.
      a = await analyseAudioParallel(audio, { source: file });
    }
    const seconds = (performance.now() - t0) / 1000;
    const s = summarise(a);
    console.log(`${file}: ${a.sampleRate} Hz, ${wav?.channels ?? audio.channels.length} channel(s)`);
    console.log(`  duration      ${s.duration.toFixed(3)} s (analysed in ${seconds.toFixed(2)} s)`);
    console.log(
      `  voiced share  ${(100 * s.voicedShare).toFixed(1)} % of ${a.features.pitchHz.length} frames at ${a.features.fps} fps`,
    );
    console.log(
      `  median pitch  ${s.medianPitchHz === null ? 'none (no voiced frame)' : `${s.medianPitchHz.toFixed(1)} Hz`}`,
    );
    let transcription: AnalysisTranscription | null = null;
    try {
      transcription = await transcribeAnalysis(audio, a, file);
    } catch (e) {
      if (!(e instanceof FormatError)) throw e;
      // A missing or broken phone model: the analysis is still worth writing.
      console.warn(`warning: no transcription: ${e.message}`);
    }
    for (const line of transcription ? transcriptionSummary(transcription.detail) : [])
      console.log(`  ${line}`);
    if (out !== undefined) {
      if (/\.textgrid$/i.test(out)) {
        if (transcription === null) {
          console.error(
            `${out}: TextGrid output needs the phone model (${DEFAULT_MODEL_PATH}), which did not load`,
          );
          return 1;
        }
        writeFileSync(out, writeLaughTextGrid(transcription.detail.segments, { xmax: a.duration }));
      } else writeFileSync(out, `${JSON.stringify(analysisJson(file, a, transcription ?? undefined))}\n`);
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

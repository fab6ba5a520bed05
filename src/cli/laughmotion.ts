#!/usr/bin/env node
/**
 * The `laughmotion` command (package.json `bin`): `synth` turns a laugh recording into an animation
 * file; `analyze`, `corpus`, `train` and `evaluate` dispatch to the repository's CLI modules.
 * Exit codes: 0 ok, 1 runtime failure (the message names the file), 2 usage error.
 */
import { existsSync, readFileSync, realpathSync, writeFileSync } from 'node:fs';
import { extname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';
import type { AudioFeatures, PhoneSegment } from '../core/types.ts';
import type { Laugh } from '../laugh.ts';
import type { ModelType } from '../models/bundle.ts';

// The pipeline is imported when a command runs, so --help and usage errors answer at once.
/** --model must name a registered model kind (src/models/kinds/). */
async function checkModel(model: string): Promise<void> {
  const { modelKindIds } = await import('../models/kinds/index.ts');
  if (!modelKindIds().includes(model))
    throw new UsageError(`--model: expected one of ${modelKindIds().join(', ')}, found "${model}"`);
}

/** A usage error: printed with the command's help, exit code 2. */
class UsageError extends Error {}

const SOURCE = import.meta.url.endsWith('.ts');
const EXT = SOURCE ? '.ts' : '.js';

const TOP_HELP = `laughmotion: upper-body laughter animation from laughter audio (Ding et al., IVA 2014)

usage: laughmotion <command> [options]    (laughmotion <command> --help for details)

commands:
  synth <audio> -o <out.bvh|.glb|.json|.csv>    synthesize head and torso motion (and the face: .glb, .json)
  analyze <audio> [--out x.json|x.TextGrid]     Praat pitch and intensity, and the automatic transcription
  laugh --duration 2.5 --intensity 0.8 -o x.wav  laugh on command: planned sound, phones and motion
  corpus | train | evaluate                     the study kit (from a clone of the repository)

exit codes: 0 ok, 1 failure (the message names the file), 2 usage error`;

const SYNTH_HELP = `usage: laughmotion synth <audio> -o <out.bvh|out.glb|out.json|out.csv> [options]

Analyses the audio (pitch, energy), transcribes its pseudo-phonemes with the shipped recognizer
(unless --textgrid gives them), and synthesizes 6 head/torso angles at 125 fps.

  -o, --out <file>       .bvh (skeleton + motion), .glb (our character with the laugh as an
                         animation, face included; needs three.js installed), .json (angles, face
                         weights, phones, features; format laughmotion-curves v1) or .csv (time_s +
                         6 angles, degrees)
  --model <m>            lhmm | tplhmm | ctplhmm (default ctplhmm)
  --seed <n>             integer seed (default 1); the same seed gives the same motion
  --textgrid <file>      phones from a Praat TextGrid (tiers "phones" and "intensity")
  --bundle <file>        a model bundle (default: the shipped models/default.json)
  --expressiveness <g>   motion gain around the rest pose, 0..4 (default 1)
  -q, --quiet            no progress on stderr
  -h, --help             this help

The audio: WAV (any PCM/float format); Ogg, MP3, FLAC... through sox or ffmpeg when installed.`;

const ANALYZE_HELP = `usage: laughmotion analyze <audio> [--out <file.json | file.TextGrid>]

Praat-exact pitch and intensity at 125 fps and the automatic pseudo-phoneme transcription;
prints a summary; --out writes the tracks (JSON) or the transcription (TextGrid).`;

const LAUGH_HELP = `usage: laughmotion laugh (--duration <s> --intensity <0..1> | --schedule <file.json>) -o <out.wav> [options]

Plans a laugh with the shipped laugh planner (pseudo-phonemes, pitch and energy), renders its sound
with the laughter voice and synthesizes the head and torso motion from the same plan.

  --duration <s>         length of the laugh in seconds (0.3 .. 3600)
  --intensity <u>        0 (like the quietest trained bouts) .. 1 (the loudest)
  --schedule <file>      JSON [{ "at": 0.4, "duration": 2.5, "intensity": 0.8 }, ...] instead of the two above
  -o, --out <file.wav>   the sound (16-bit PCM WAV)
  --motion <file>        the motion: .bvh, .csv or .json (as synth writes them)
  --textgrid <file>      the planned phones as a Praat TextGrid
  --voice <id>           default | low | high (default default)
  --sample-rate <Hz>     audio rate (default 44100)
  --model <m>            lhmm | tplhmm | ctplhmm (default ctplhmm)
  --seed <n>             integer seed (default 1); plan, sound and motion all follow it
  --bundle <file>        a motion model bundle (default: the shipped models/default.json)
  --planner <file>       a laugh planner (default: the shipped models/planner.json)
  -q, --quiet            no progress on stderr
  -h, --help             this help`;

const STUDY_KIT = ['corpus', 'train', 'evaluate'] as const;

function progress(quiet: boolean, text: string): void {
  if (!quiet) process.stderr.write(`laughmotion: ${text}\n`);
}

function intOption(name: string, value: string | undefined, fallback: number): number {
  if (value === undefined) return fallback;
  const n = Number(value);
  if (!Number.isSafeInteger(n)) throw new UsageError(`--${name}: expected an integer, found "${value}"`);
  return n;
}

/** The take as plain JSON (the demo page's "JSON curves" export, format laughmotion-curves v1). */
async function curvesText(laugh: Laugh, label: string): Promise<string> {
  const { curvesJson } = await import('../app/exports.ts');
  return curvesJson({
    label,
    model: laugh.model,
    seed: laugh.seed,
    motion: laugh.motion,
    face: laugh.face,
    phones: laugh.phones,
    features: laugh.features,
  });
}

async function synth(argv: string[]): Promise<number> {
  const { values, positionals } = parseArgs({
    args: argv,
    allowPositionals: true,
    options: {
      out: { type: 'string', short: 'o' },
      model: { type: 'string' },
      seed: { type: 'string' },
      textgrid: { type: 'string' },
      bundle: { type: 'string' },
      expressiveness: { type: 'string' },
      quiet: { type: 'boolean', short: 'q' },
      help: { type: 'boolean', short: 'h' },
    },
  });
  if (values.help) {
    console.log(SYNTH_HELP);
    return 0;
  }
  if (positionals.length !== 1) throw new UsageError('synth: expected one audio file');
  const input = positionals[0];
  const out = values.out;
  if (!out) throw new UsageError('synth: -o <out.bvh|out.glb|out.json|out.csv> is required');
  const kind = extname(out).toLowerCase();
  if (!['.bvh', '.json', '.csv', '.glb'].includes(kind))
    throw new UsageError(`${out}: expected a .bvh, .glb, .json or .csv file name`);
  const model = (values.model ?? 'ctplhmm') as ModelType;
  await checkModel(model);
  const seed = intOption('seed', values.seed, 1);
  let expressiveness: number | undefined;
  if (values.expressiveness !== undefined) {
    expressiveness = Number(values.expressiveness);
    if (!(expressiveness >= 0 && expressiveness <= 4))
      throw new UsageError(`--expressiveness: expected a number in [0, 4], found "${values.expressiveness}"`);
  }
  const quiet = values.quiet ?? false;
  // Before the long work, so that a missing three.js is reported at once.
  const glb = kind === '.glb' ? await glbWriter(out) : null;
  const [
    { readAudioFile },
    { analyseAudioParallel, closeSharedPitchPools },
    { readLaughTextGrid },
    { DEFAULT_MODEL_FILES, loadBundleFile, loadDefaultPhoneModel },
    { laughFromAudio },
  ] = await Promise.all([
    import('../analysis/node/read-audio-file.ts'),
    import('../analysis/node/parallel-analysis.ts'),
    import('../formats/laugh-textgrid.ts'),
    import('../node-models.ts'),
    import('../laugh.ts'),
  ]);

  const t0 = performance.now();
  const audio = readAudioFile(input, (w) => console.warn(`laughmotion: warning: ${w}`));
  const seconds = (audio.channels[0]?.length ?? 0) / audio.sampleRate;
  let phones: PhoneSegment[] | undefined;
  if (values.textgrid) {
    const tgFile = values.textgrid;
    if (!existsSync(tgFile)) throw new Error(`${tgFile}: no such file`);
    const tg = readLaughTextGrid(new Uint8Array(readFileSync(tgFile)), tgFile);
    for (const w of tg.warnings) progress(quiet, `warning: ${w}`);
    phones = tg.phones;
  }
  const bundleFile = values.bundle ?? DEFAULT_MODEL_FILES.bundle;
  if (!existsSync(bundleFile)) throw new Error(`${bundleFile}: no such file`);
  progress(quiet, `${input}: ${seconds.toFixed(2)} s at ${audio.sampleRate} Hz; pitch and energy ...`);
  let features: AudioFeatures;
  try {
    features = (await analyseAudioParallel(audio, { source: input })).features;
  } finally {
    await closeSharedPitchPools();
  }
  const phoneModel = phones ? undefined : await loadDefaultPhoneModel();
  try {
    if (!phones) progress(quiet, `${input}: transcribing pseudo-phonemes ...`);
    const bundle = await loadBundleFile(bundleFile);
    progress(quiet, `${input}: synthesizing (${model.toUpperCase()}, seed ${seed}) ...`);
    const laugh = await laughFromAudio(audio, bundle, {
      model,
      seed,
      features,
      name: input,
      ...(phones ? { phones } : {}),
      ...(phoneModel ? { phoneModel } : {}),
      ...(expressiveness === undefined ? {} : { expressiveness }),
    });
    let text: string | Uint8Array;
    if (glb) text = await glb.laughToGlb(laugh);
    else if (kind === '.bvh') {
      const [{ motionToBvh }, { writeBvh }] = await Promise.all([
        import('../formats/bvh-motion.ts'),
        import('../formats/bvh.ts'),
      ]);
      text = writeBvh(motionToBvh(laugh.motion));
    } else if (kind === '.csv')
      text = (await import('../formats/motion-csv.ts')).writeMotionCsv(laugh.motion);
    else text = await curvesText(laugh, `${model} seed ${seed}`);
    writeFileSync(out, text);
    const frames = laugh.motion.streams[0]?.length ?? 0;
    const nonSilent = laugh.phones.filter((p) => p.label !== 'sil').length;
    progress(
      quiet,
      `wrote ${out}: ${frames} frames at ${laugh.motion.fps} fps, ${nonSilent} phones (${laugh.phonesSource}), ${((performance.now() - t0) / 1000).toFixed(1)} s`,
    );
    return 0;
  } finally {
    await phoneModel?.classifier.release();
  }
}

function numberOption(name: string, value: string | undefined, lo: number, hi: number): number | undefined {
  if (value === undefined) return undefined;
  const n = Number(value);
  if (!(n >= lo && n <= hi))
    throw new UsageError(`--${name}: expected a number from ${lo} to ${hi}, found "${value}"`);
  return n;
}

async function laughCommand(argv: string[]): Promise<number> {
  const { values, positionals } = parseArgs({
    args: argv,
    allowPositionals: true,
    options: {
      duration: { type: 'string' },
      intensity: { type: 'string' },
      schedule: { type: 'string' },
      out: { type: 'string', short: 'o' },
      motion: { type: 'string' },
      textgrid: { type: 'string' },
      voice: { type: 'string' },
      'sample-rate': { type: 'string' },
      model: { type: 'string' },
      seed: { type: 'string' },
      bundle: { type: 'string' },
      planner: { type: 'string' },
      quiet: { type: 'boolean', short: 'q' },
      help: { type: 'boolean', short: 'h' },
    },
  });
  if (values.help) {
    console.log(LAUGH_HELP);
    return 0;
  }
  if (positionals.length) throw new UsageError(`laugh: unexpected argument "${positionals[0]}"`);
  const out = values.out;
  if (!out || extname(out).toLowerCase() !== '.wav') throw new UsageError('laugh: -o <out.wav> is required');
  const motionKind = values.motion ? extname(values.motion).toLowerCase() : null;
  if (motionKind && !['.bvh', '.csv', '.json'].includes(motionKind))
    throw new UsageError(`${values.motion}: expected a .bvh, .csv or .json file name`);
  const duration = numberOption('duration', values.duration, 0.3, 3600);
  const intensity = numberOption('intensity', values.intensity, 0, 1);
  if (values.schedule && (duration !== undefined || intensity !== undefined))
    throw new UsageError('laugh: give --schedule or --duration/--intensity, not both');
  if (!values.schedule && (duration === undefined || intensity === undefined))
    throw new UsageError('laugh: --duration and --intensity (or --schedule) are required');
  const model = (values.model ?? 'ctplhmm') as ModelType;
  await checkModel(model);
  const { LAUGH_VOICES } = await import('../planner/laugh-voices.ts');
  if (values.voice && !LAUGH_VOICES.some((v) => v.id === values.voice))
    throw new UsageError(
      `--voice: expected one of ${LAUGH_VOICES.map((v) => v.id).join(', ')}, found "${values.voice}"`,
    );
  const sampleRate = numberOption('sample-rate', values['sample-rate'], 8000, 192000);
  const seed = intOption('seed', values.seed, 1);
  const quiet = values.quiet ?? false;
  const [
    { DEFAULT_MODEL_FILES, loadBundleFile, loadPlannerFile },
    { laugh },
    { parseSchedule },
    { encodeWav },
  ] = await Promise.all([
    import('../node-models.ts'),
    import('../planned-laugh.ts'),
    import('../planner/schedule.ts'),
    import('../formats/wav.ts'),
  ]);
  const t0 = performance.now();
  const bundleFile = values.bundle ?? DEFAULT_MODEL_FILES.bundle;
  const plannerFile = values.planner ?? DEFAULT_MODEL_FILES.planner;
  for (const f of [bundleFile, plannerFile, values.schedule])
    if (f !== undefined && !existsSync(f)) throw new Error(`${f}: no such file`);
  const schedule = values.schedule
    ? parseSchedule(readFileSync(values.schedule, 'utf8'), values.schedule)
    : undefined;
  const [bundle, planner] = await Promise.all([loadBundleFile(bundleFile), loadPlannerFile(plannerFile)]);
  const result = laugh(bundle, {
    planner,
    seed,
    model,
    ...(schedule ? { schedule } : { duration, intensity }),
    ...(values.voice ? { voice: values.voice } : {}),
    ...(sampleRate === undefined ? {} : { sampleRate: Math.round(sampleRate) }),
  });
  writeFileSync(out, encodeWav(result.audio, { bitDepth: 16 }));
  if (values.motion) {
    let text: string;
    if (motionKind === '.bvh') {
      const [{ motionToBvh }, { writeBvh }] = await Promise.all([
        import('../formats/bvh-motion.ts'),
        import('../formats/bvh.ts'),
      ]);
      text = writeBvh(motionToBvh(result.motion));
    } else if (motionKind === '.csv')
      text = (await import('../formats/motion-csv.ts')).writeMotionCsv(result.motion);
    else text = await curvesText(result, `planned laugh, ${model} seed ${seed}`);
    writeFileSync(values.motion, text);
  }
  if (values.textgrid) {
    const { writeLaughTextGrid } = await import('../formats/laugh-textgrid.ts');
    writeFileSync(values.textgrid, writeLaughTextGrid(result.phones, { xmax: result.duration }));
  }
  const sounding = result.phones.filter((p) => p.label !== 'sil').length;
  progress(
    quiet,
    `wrote ${[out, values.motion, values.textgrid].filter(Boolean).join(', ')}: ${result.duration.toFixed(2)} s, ` +
      `${sounding} phones, ${result.motion.streams[0]?.length ?? 0} motion frames (${model.toUpperCase()}, seed ${seed}), ` +
      `${((performance.now() - t0) / 1000).toFixed(1)} s`,
  );
  return 0;
}

/** The GLB writer; three.js is an optional peer dependency of the package. */
async function glbWriter(out: string): Promise<typeof import('../three/export-glb.ts')> {
  try {
    return await import('../three/export-glb.ts');
  } catch (e) {
    if ((e as { code?: string }).code === 'ERR_MODULE_NOT_FOUND')
      throw new Error(`${out}: .glb output needs three.js (npm install three): ${(e as Error).message}`);
    throw e;
  }
}

async function analyze(argv: string[]): Promise<number> {
  if (argv.includes('--help') || argv.includes('-h')) {
    console.log(ANALYZE_HELP);
    return 0;
  }
  return (await import('./analyze.ts')).main(argv);
}

/**
 * corpus / train / evaluate run their module as a script, which reads process.argv and sets the
 * exit code itself when its (possibly still running) work ends: null = leave the process alone.
 */
async function studyKit(command: (typeof STUDY_KIT)[number], argv: string[]): Promise<number | null> {
  const file = fileURLToPath(new URL(`./${command}${EXT}`, import.meta.url));
  if (!existsSync(file)) {
    console.error(
      `laughmotion ${command}: part of the study kit, which runs from a clone of the repository\n` +
        `  (its worker threads and plotting libraries are not in the npm package):\n` +
        `  git clone <repository> && cd laughmotion && npm ci && npm run ${command} -- ${argv.join(' ')}`,
    );
    return 1;
  }
  process.argv = [process.argv[0], file, ...argv];
  await import(file);
  return null;
}

export async function main(argv: string[]): Promise<number | null> {
  const [command, ...rest] = argv;
  try {
    if (command === undefined || command === '--help' || command === '-h' || command === 'help') {
      console.log(TOP_HELP);
      return command === undefined ? 2 : 0;
    }
    if (command === '--version' || command === '-v') {
      const pkg = JSON.parse(readFileSync(new URL('../../package.json', import.meta.url), 'utf8')) as {
        version: string;
      };
      console.log(pkg.version);
      return 0;
    }
    if (command === 'synth') return await synth(rest);
    if (command === 'analyze') return await analyze(rest);
    if (command === 'laugh') return await laughCommand(rest);
    if ((STUDY_KIT as readonly string[]).includes(command))
      return await studyKit(command as (typeof STUDY_KIT)[number], rest);
    throw new UsageError(`unknown command "${command}"`);
  } catch (e) {
    if (e instanceof UsageError || (e as { code?: string }).code?.startsWith('ERR_PARSE_ARGS')) {
      console.error(`laughmotion: ${(e as Error).message}`);
      console.error(command === 'synth' ? SYNTH_HELP : command === 'laugh' ? LAUGH_HELP : TOP_HELP);
      return 2;
    }
    console.error(`laughmotion: error: ${(e as Error).message}`);
    return 1;
  }
}

// Run when this file is the entry point, also through npm's node_modules/.bin symlink.
const invoked = process.argv[1];
if (invoked && existsSync(invoked) && realpathSync(invoked) === fileURLToPath(import.meta.url)) {
  // process.exit: onnxruntime's threads would otherwise keep the process alive.
  main(process.argv.slice(2)).then((code) => {
    if (code !== null) process.exit(code);
  });
}

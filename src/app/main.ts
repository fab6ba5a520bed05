import type { AudioData, AudioFeatures, Motion, PhoneSegment } from '../core/types.ts';
import type { FaceTrack } from '../face/face-shapes.ts';
import { synthesizeFace } from '../face/synthesize-face.ts';
import { readLaughTextGrid } from '../formats/laugh-textgrid.ts';
import { readMotionCsv } from '../formats/motion-csv.ts';
import { AudioClockedPlayer } from '../render/audio-clocked-player.ts';
import { checkLaughter, describeLaughterCheck, type LaughterCheck } from '../analysis/laughter-check.ts';
import { Greeting } from './greeting.ts';
import { describeAvatar, detectedFacingLabel, facingChoice, parseAvatarMap } from './avatar-panel.ts';
import { shoulderArmMotion } from '../render/shoulder-rules.ts';
import { LiveSession } from './live.ts';
import type { MakeLaughPanel } from './make-laugh-panel.ts';
import { PipelineClient } from './pipeline-client.ts';
import type { AnalysisResult, ModelChoice, PipelineStatus } from './pipeline-messages.ts';
import type { PhoneEditor } from './phone-editor.ts';
import type { PlotData, Plots } from './plots.ts';
import { loadAvatar, SceneView } from './scene-view.ts';
import { QualityGovernor, qualityLevels } from '../render/quality-governor.ts';
import './styles.css';

/**
 * The demo page: inputs -> worker pipeline -> clips on one or two figures, audio-clocked playback, plots, exports.
 * The first frame needs only the stage, one figure and the greeting's recorded motion (its files fetched by
 * index.html while this script loads); the worker, the models, the plots, the phone editor, the Make-it-laugh
 * panel and the exports load after that frame is on screen (startPanels).
 */
type Choice = ModelChoice | 'recorded';

interface SampleInfo {
  id: string;
  title: string;
  wav: string;
  textGrid: string;
  motionCsv?: string;
  duration: number;
}

interface Source {
  name: string;
  buffer: AudioBuffer;
  audio: AudioData;
  givenPhones?: PhoneSegment[];
  recorded?: Motion;
  /** A planned laugh's own phones and pitch/energy (make-laugh-panel.ts): used instead of analysing its sound. */
  planned?: { phones: PhoneSegment[]; features: AudioFeatures };
}

export interface DemoTake {
  label: string;
  model: Choice;
  seed: number;
  motion: Motion;
  face: FaceTrack;
  /** False when the angles are a placeholder (no synthesis in this build): the face still plays. */
  hasMotion: boolean;
  /** The gain the take was synthesized with (recorded motion: 1, shown as recorded). */
  expressiveness: number;
}

const $ = <T extends HTMLElement>(id: string): T => document.getElementById(id) as T;
const ui = {
  canvas: $<HTMLCanvasElement>('canvas'),
  sample: $<HTMLSelectElement>('sample'),
  loadSample: $<HTMLButtonElement>('load-sample'),
  upload: $<HTMLInputElement>('upload'),
  micRecord: $<HTMLButtonElement>('mic-record'),
  micLive: $<HTMLButtonElement>('mic-live'),
  micLevel: $<HTMLMeterElement>('mic-level'),
  liveLag: $<HTMLOutputElement>('live-lag'),
  model: $<HTMLSelectElement>('model'),
  model2: $<HTMLSelectElement>('model2'),
  compare: $<HTMLInputElement>('compare'),
  phonesSource: $<HTMLSelectElement>('phones-source'),
  seed: $<HTMLInputElement>('seed'),
  newTake: $<HTMLButtonElement>('new-take'),
  expressiveness: $<HTMLInputElement>('expressiveness'),
  expressivenessValue: $<HTMLOutputElement>('expressiveness-value'),
  expressivenessNote: $<HTMLParagraphElement>('expressiveness-note'),
  modelNote: $<HTMLParagraphElement>('model-note'),
  play: $<HTMLButtonElement>('play'),
  loop: $<HTMLInputElement>('loop'),
  scrub: $<HTMLInputElement>('scrub'),
  time: $<HTMLOutputElement>('time'),
  status: $<HTMLParagraphElement>('status'),
  laughCheck: $<HTMLParagraphElement>('laugh-check'),
  greetSound: $<HTMLButtonElement>('greet-sound'),
  qualityNote: $<HTMLParagraphElement>('quality-note'),
  alert: $<HTMLDivElement>('alert'),
  alertText: $<HTMLSpanElement>('alert-text'),
  alertClose: $<HTMLButtonElement>('alert-close'),
  uploadNote: $<HTMLParagraphElement>('upload-note'),
  seedNote: $<HTMLParagraphElement>('seed-note'),
  busy: $<HTMLDivElement>('busy'),
  busyText: $<HTMLSpanElement>('busy-text'),
  progress: $<HTMLProgressElement>('progress'),
  takeLabels: $<HTMLDivElement>('take-labels'),
  plots: $<HTMLDivElement>('plots'),
  bundle: $<HTMLInputElement>('bundle'),
  avatar: $<HTMLInputElement>('avatar'),
  avatarMap: $<HTMLInputElement>('avatar-map'),
  avatarReset: $<HTMLButtonElement>('avatar-reset'),
  avatarFacing: $<HTMLSelectElement>('avatar-facing'),
  avatarNote: $<HTMLParagraphElement>('avatar-note'),
  exports: {
    bvh: $<HTMLButtonElement>('export-bvh'),
    gltf: $<HTMLButtonElement>('export-gltf'),
    json: $<HTMLButtonElement>('export-json'),
    textgrid: $<HTMLButtonElement>('export-textgrid'),
    webm: $<HTMLButtonElement>('export-webm'),
  },
};

/**
 * The model menus list the registered model kinds (models/kinds/): the most elaborate first, then
 * the recorded motion; the side-by-side menu starts with the recorded motion.
 */
async function listModelKinds(): Promise<void> {
  const { modelKinds } = await import('../models/kinds/index.ts');
  const recordedOption = ui.model.options[0];
  for (const k of [...modelKinds()].reverse()) ui.model.add(new Option(k.description, k.id), recordedOption);
  ui.model.value = ui.model.options[0].value;
  for (const k of modelKinds()) ui.model2.add(new Option(k.label, k.id));
  ui.model2.value = 'recorded';
}

/** Made on first need, after the first frame: a page's first AudioContext starts the browser's audio service. */
let audioContext: AudioContext | null = null;
const audio = (): AudioContext => {
  audioContext ??= new AudioContext();
  return audioContext;
};
// The page's HTML is painted first (the stage says "Loading the character…"): the work below keeps this
// thread busy for a while. After the next paint, or 100 ms at most (no frames in a hidden tab).
await new Promise<void>((resolve) => {
  requestAnimationFrame(() => setTimeout(resolve, 0));
  setTimeout(resolve, 100);
});
const view = new SceneView(ui.canvas);
const player = new AudioClockedPlayer(audio);
/** Loaded after the first frame (startPanels); the latest data waits in plotData until then. */
let plots: Plots | null = null;
let plotData: PlotData | null = null;
let phoneEditor: PhoneEditor | null = null;
let makeLaugh: MakeLaughPanel | null = null;
/** The pipeline worker starts after the first frame: its start-up and the models' parse would share the cores with it. */
let pipeline: PipelineClient | null = null;
const client = (): PipelineClient => {
  pipeline ??= new PipelineClient();
  return pipeline;
};
const live = new LiveSession(audio);
const greeting = new Greeting(
  player,
  ui.greetSound,
  () => ui.loop.checked,
  () => setPlayButton(player.isPlaying && !greeting.active),
);
let status: PipelineStatus | null = null;
let source: Source | null = null;
let analysis: AnalysisResult | null = null;
/** The sound the page greeted with (played before the models were loaded). */
let greetedSource: Source | null = null;
let statusPromise: Promise<void> | null = null;
/** Loads the models once (the worker's status), with the busy indicator. */
function loadStatus(): Promise<void> {
  statusPromise ??= busy('loading the models', () => client().status()).then((s) => {
    if (!status) status = s;
    performance.mark('laugh:status');
    applyStatus();
  });
  return statusPromise;
}
/** How much of the loaded sound looks like laughter (src/analysis/laughter-check.ts). */
let laughCheck: LaughterCheck | null = null;
let takes: DemoTake[] = [];
let samples: SampleInfo[] = [];
let firstFrameMarked = false;
let firstFramePresented = false;
/**
 * Resolved once the first animated frame is on screen (or there is none to wait for, 10 s at most):
 * what the first frame does not need starts then (start()).
 */
let firstFrameShown: () => void = () => {};
const firstFrame = new Promise<void>((resolve) => {
  firstFrameShown = resolve;
});
setTimeout(() => firstFrameShown(), 10_000);
/**
 * The first render waits for the greeting's take (10 s at most): on software GL the compositor reads every
 * presented WebGL frame back (ReadPixels), and the first one waits for the GPU process to compile and
 * draw everything (seconds under load), holding the main thread, so a render before the greeting's
 * files have been read only delays them. The shaders compile meanwhile in the background (three's
 * compileAsync: KHR_parallel_shader_compile), so the first render is the first animated frame.
 */
let mayRender = false;
let shadersReady = false;
/** Until the greeting's take is made or has failed (or there is no sample to greet with). */
let greetPending = true;
/** The video export draws the frames itself. */
let exporting = false;
const loopStart = performance.now();
let busyCount = 0;
/** Set when the picture may have changed without the playhead moving (new take, avatar, resize). */
let dirty = true;

function say(text: string, error = false): void {
  ui.status.textContent = text;
  ui.status.classList.toggle('error', error);
  // An error stays over the stage until dismissed or superseded by the next result.
  ui.alertText.textContent = error ? text : '';
  ui.alert.hidden = !error;
  ui.alert.classList.remove('warn');
  if (error) console.warn(text);
}

/** The seed field's value as the integer actually used; a wrong entry is corrected in the field. */
function seedValue(): number {
  const raw = ui.seed.value.trim();
  const n = Number(raw);
  const used = Number.isFinite(n) ? Math.min(4294967295, Math.max(0, Math.floor(n))) : 0;
  if (raw !== String(used)) {
    ui.seed.value = String(used);
    ui.seedNote.textContent = `The seed is a whole number ≥ 0: "${raw}" was read as ${used}.`;
    ui.seedNote.classList.add('warn');
  } else if (ui.seedNote.classList.contains('warn')) {
    ui.seedNote.textContent = '';
    ui.seedNote.classList.remove('warn');
  }
  return used;
}

/** The sample menu names what is loaded: a sample, or an entry for the visitor's own sound. */
function showSourceInMenu(label: string, sampleId?: string): void {
  let own = ui.sample.querySelector<HTMLOptionElement>('option[data-own]');
  if (sampleId !== undefined) {
    own?.remove();
    ui.sample.value = sampleId;
    ui.loadSample.disabled = false;
    return;
  }
  if (!own) {
    own = document.createElement('option');
    own.dataset.own = '';
    own.value = '';
    ui.sample.prepend(own);
  }
  own.textContent = label;
  ui.sample.value = '';
  // Nothing to (re)load from the menu until a sample is picked.
  ui.loadSample.disabled = true;
}

/** The laughter check under the status; a sound that is not (mostly) laughter is also said over the stage. */
function showLaughCheck(): void {
  const c = laughCheck;
  const text = c ? describeLaughterCheck(c) : '';
  const doubtful = !!c && c.verdict !== 'laughter';
  ui.laughCheck.textContent = text;
  ui.laughCheck.classList.toggle('warn', doubtful);
  if (doubtful && ui.alert.hidden) {
    ui.alertText.textContent = text;
    ui.alert.hidden = false;
    ui.alert.classList.add('warn');
  } else if (!doubtful && ui.alert.classList.contains('warn')) {
    // The warning was about the previous sound; an error (no 'warn') stays until superseded.
    ui.alert.hidden = true;
    ui.alert.classList.remove('warn');
  }
}

async function busy<T>(label: string, job: () => Promise<T>): Promise<T> {
  busyCount++;
  ui.busy.hidden = false;
  ui.busyText.textContent = label;
  ui.progress.removeAttribute('value');
  try {
    return await job();
  } finally {
    if (--busyCount === 0) ui.busy.hidden = true;
  }
}
const progress = (stage: string, fraction: number) => {
  ui.busyText.textContent = stage;
  ui.progress.value = fraction;
};

function audioDataOf(buffer: AudioBuffer): AudioData {
  const channels: Float32Array[] = [];
  for (let c = 0; c < buffer.numberOfChannels; c++) channels.push(buffer.getChannelData(c).slice());
  return { sampleRate: buffer.sampleRate, channels };
}

async function decode(bytes: ArrayBuffer, name: string): Promise<AudioBuffer> {
  try {
    return await audio().decodeAudioData(bytes);
  } catch (e) {
    throw new Error(
      `${name}: the browser could not decode this audio (${(e as Error).message || 'unknown format'})`,
    );
  }
}

// ---------- model availability (honest about missing parts) ----------
function applyStatus(): void {
  const s = status;
  if (!s) return;
  const notes: string[] = [];
  const synthOk = s.synthesis.ok;
  const hasRecorded = !!source?.recorded;
  for (const sel of [ui.model, ui.model2]) {
    for (const opt of Array.from(sel.options)) {
      const v = opt.value as Choice;
      opt.disabled = v === 'recorded' ? !hasRecorded : !synthOk || !s.models.includes(v as ModelChoice);
    }
    if (sel.selectedOptions[0]?.disabled) {
      const ok = Array.from(sel.options).find((o) => !o.disabled);
      if (ok) sel.value = ok.value;
    }
  }
  if (!synthOk) notes.push(`Synthesis unavailable: ${s.synthesis.note}.`);
  else if (s.bundleInfo) notes.push(`Models: ${s.bundleInfo}.`);
  if (!hasRecorded) notes.push('Recorded motion exists only for the samples.');
  const autoOpt = ui.phonesSource.options[1];
  autoOpt.disabled = !s.transcription.ok;
  ui.phonesSource.options[0].disabled = !source?.givenPhones;
  if (!s.transcription.ok) notes.push(`Automatic phones unavailable: ${s.transcription.note}.`);
  if (source && !source.givenPhones && s.transcription.ok) ui.phonesSource.value = 'auto';
  if (source?.givenPhones && ui.phonesSource.value === 'auto' && !s.transcription.ok)
    ui.phonesSource.value = 'given';
  const anyModel = Array.from(ui.model.options).some((o) => !o.disabled);
  ui.newTake.disabled = !synthOk;
  ui.expressiveness.disabled = !synthOk;
  ui.compare.disabled = !anyModel;
  ui.model.disabled = !anyModel;
  ui.micLive.disabled = !live.supported();
  ui.modelNote.textContent = notes.join(' ');
  showExpressiveness();
}

// ---------- the pipeline ----------
async function setSource(src: Source): Promise<void> {
  greeting.end();
  setPlayButton(false);
  live.stop();
  setLiveButton(false);
  player.pause();
  // A new sound starts at its beginning (makeTakes keeps the playhead only for a new take).
  player.seek(0);
  source = src;
  applyStatus();
  await analyse();
}

async function analyse(): Promise<void> {
  if (!source) return;
  const src = source;
  const useGiven = ui.phonesSource.value === 'given' && !!src.givenPhones;
  if (useGiven && src.planned) {
    const duration = src.buffer.duration;
    analysis = {
      features: src.planned.features,
      phones: src.planned.phones,
      phonesSource: 'planned',
      duration,
    };
    laughCheck = null;
    showLaughCheck();
    await makeTakes();
    return;
  }
  // Without a transcription model, an upload still gets its pitch and energy (the face follows them).
  const phones = useGiven ? src.givenPhones : status?.transcription.ok ? undefined : [];
  performance.mark('laugh:analysis-start');
  const pending = busy('analysing', () => client().analyze(src.audio, src.name, phones, progress));
  analysis = await pending;
  performance.mark('laugh:analysis-end');
  laughCheck = checkLaughter(analysis.features);
  showLaughCheck();
  await makeTakes();
}

function zeroMotion(duration: number): Motion {
  const n = Math.max(2, Math.round(duration * 125));
  return { fps: 125, streams: Array.from({ length: 6 }, () => new Float64Array(n)) };
}

async function makeTake(model: Choice, seed: number): Promise<DemoTake> {
  const a = analysis!;
  const features: AudioFeatures = a.features;
  // Before the models are loaded a sample greets with its recorded motion.
  if ((model === 'recorded' || !status) && source?.recorded) {
    const face = await client().face(a.phones, features, seed, a.duration);
    const motion = source!.recorded!;
    return { label: 'Recorded', model: 'recorded', seed, motion, face, hasMotion: true, expressiveness: 1 };
  }
  if (!status?.synthesis.ok || a.phones.length === 0 || model === 'recorded') {
    const face = await client().face(a.phones, features, seed, a.duration);
    const motion = zeroMotion(a.duration);
    return { label: 'Face only', model, seed, motion, face, hasMotion: false, expressiveness: 1 };
  }
  const m = model as ModelChoice;
  const gain = expressiveness();
  const r = await client().synthesize(a.phones, features, m, seed, a.duration, progress, gain);
  const label = gain === 1 ? m.toUpperCase() : `${m.toUpperCase()} ×${gain.toFixed(1)}`;
  return { label, model: m, seed, motion: r.motion, face: r.face, hasMotion: true, expressiveness: gain };
}

/** The slider's gain, rounded to its step (0..2). */
function expressiveness(): number {
  const v = Math.round(Number(ui.expressiveness.value) * 10) / 10;
  return Number.isFinite(v) ? Math.min(2, Math.max(0, v)) : 1;
}

/** The slider's value, and a note saying that recorded motion is not scaled. */
function showExpressiveness(): void {
  ui.expressivenessValue.value = `${expressiveness().toFixed(1)}×`;
  const recorded = [ui.model.value, ...(ui.compare.checked ? [ui.model2.value] : [])].includes('recorded');
  ui.expressivenessNote.textContent = recorded
    ? 'Recorded motion is shown as recorded: the gain applies to the synthesized takes only.'
    : 'Gain on the synthesized head, torso, shoulder and arm motion around the rest pose (1 = as trained).';
}

async function makeTakes(): Promise<void> {
  if (!analysis || !source) return;
  // Only the greeting plays before the models are loaded; anything the visitor chose waits for them.
  if (!status && source !== greetedSource) await loadStatus();
  const seed = seedValue();
  const choices: Choice[] = [ui.model.value as Choice];
  if (ui.compare.checked && !ui.model2.selectedOptions[0]?.disabled) choices.push(ui.model2.value as Choice);
  const wasPlaying = player.isPlaying;
  const wasMuted = player.muted;
  const at = player.time;
  try {
    takes = await busy('synthesizing', async () => {
      const out: DemoTake[] = [];
      for (const c of choices) out.push(await makeTake(c, seed));
      return out;
    });
  } catch (e) {
    say(`Synthesis failed: ${(e as Error).message}`, true);
    return;
  }
  showTakes();
  const phonesNote =
    analysis.phonesSource === 'given'
      ? 'phones from the TextGrid'
      : analysis.phonesSource === 'planned'
        ? 'phones, pitch and energy planned'
        : 'phones transcribed automatically';
  say(
    `${source.name}: ${analysis.phones.length} phones (${phonesNote}); ${takes.map((t) => t.label).join(' vs ')}, seed ${seed}.`,
  );
  showLaughCheck();
  player.seek(Math.min(at, player.duration));
  if (wasPlaying) await player.play({ muted: wasMuted });
  if (takes.some((t) => t.model !== 'recorded') && !performance.getEntriesByName('laugh:model-take').length)
    performance.mark('laugh:model-take');
}

/** Draws the latest plot data (once the plots have loaded). */
function showPlots(): void {
  if (!plots || !plotData) return;
  const t1 = performance.now();
  plots.set(plotData);
  plots.setTime(player.time);
  performance.measure('laugh:plots', { start: t1 });
}

function showTakes(): void {
  if (live.running) {
    // Live mode shows one figure without a clip (the live frames go on its rig).
    view.setTakes([]);
    live.rebind();
    dirty = true;
    return;
  }
  const duration = Math.max(
    source?.buffer.duration ?? 0,
    ...takes.map((t) => t.motion.streams[0].length / t.motion.fps),
  );
  const t0 = performance.now();
  const features = analysis?.features ?? null;
  view.setTakes(
    takes.map((t) => ({
      label: t.label,
      motion: t.motion,
      face: t.face,
      features,
      expressiveness: t.expressiveness,
    })),
  );
  performance.measure('laugh:clips', { start: t0 });
  dirty = true;
  player.setMixers(view.mixers);
  player.setAudio(source?.buffer ?? null, duration);
  ui.scrub.max = String(duration);
  ui.takeLabels.replaceChildren(
    ...(takes.length > 1 || view.avatarName ? takes : []).map((t, i) => {
      const s = document.createElement('span');
      s.textContent = i === 0 && view.avatarName ? `${t.label} · ${view.avatarName}` : t.label;
      return s;
    }),
  );
  plotData = {
    duration,
    takes: takes.filter((t) => t.hasMotion).map((t) => ({ label: t.label, motion: t.motion })),
    features: analysis?.features ?? null,
    phones: analysis?.phones ?? [],
    lowConfidence: analysis?.lowConfidence ?? [],
  };
  // Plots in their own task, so no single main-thread task builds clips and plots together.
  if (plots) setTimeout(showPlots, 0);
  const exportable = takes.length > 0;
  for (const b of Object.values(ui.exports)) b.disabled = !exportable;
  ui.exports.bvh.disabled = !takes[0]?.hasMotion;
  ui.play.disabled = duration <= 0;
  updateTime(0);
}

// ---------- inputs ----------
async function loadSample(info: SampleInfo, greet = false): Promise<void> {
  const [wav, tg, csv] = await Promise.all([
    fetch(info.wav).then((r) => r.arrayBuffer()),
    fetch(info.textGrid).then((r) => r.arrayBuffer()),
    info.motionCsv ? fetch(info.motionCsv).then((r) => r.arrayBuffer()) : Promise.resolve(null),
  ]);
  performance.mark('laugh:sample-fetched');
  const phones = readLaughTextGrid(new Uint8Array(tg), info.textGrid).phones;
  const recorded = csv ? readMotionCsv(new Uint8Array(csv), info.motionCsv!) : undefined;
  performance.mark('laugh:sample-parsed');
  ui.phonesSource.value = 'given';
  showSourceInMenu(info.title, info.id);
  // The file box no longer holds what is loaded.
  ui.upload.value = '';
  ui.uploadNote.textContent = '';
  ui.uploadNote.classList.remove('warn');
  if (greet && recorded) {
    // The greeting needs neither the worker, a model nor the sound: the recorded motion, a face from the
    // phones. Its sound is decoded once the first frame is on screen, and joins the muted greeting.
    const duration = Math.max(recorded.streams[0].length / recorded.fps, phones.at(-1)?.end ?? 0);
    const face = synthesizeFace(phones, { seed: 1, duration });
    takes = [
      {
        label: 'Recorded',
        model: 'recorded',
        seed: 1,
        motion: recorded,
        face,
        hasMotion: true,
        expressiveness: 1,
      },
    ];
    showTakes();
    await greeting.start({ prompt: false });
    await firstFrame;
    const buffer = await decode(wav, info.wav);
    // The visitor may have chosen another sound meanwhile.
    if (source || takes[0]?.motion !== recorded) return;
    const src = { name: info.title, buffer, audio: audioDataOf(buffer), givenPhones: phones, recorded };
    source = src;
    greetedSource = src;
    player.attachAudio(buffer);
    ui.scrub.max = String(player.duration);
    greeting.showPrompt();
    return;
  }
  const buffer = await decode(wav, info.wav);
  await setSource({ name: info.title, buffer, audio: audioDataOf(buffer), givenPhones: phones, recorded });
}

async function loadFile(file: File): Promise<void> {
  let buffer: AudioBuffer;
  try {
    buffer = await decode(await file.arrayBuffer(), file.name);
  } catch (e) {
    // The file box would otherwise show the bad file's name as if it were loaded.
    ui.upload.value = '';
    const kept = source ? `; kept ${source.name}` : '';
    ui.uploadNote.textContent = `${file.name} was not loaded${kept}.`;
    ui.uploadNote.classList.add('warn');
    throw new Error(`${(e as Error).message}${kept}.`);
  }
  ui.phonesSource.value = 'auto';
  showSourceInMenu(`Your file: ${file.name}`);
  ui.uploadNote.textContent = `Loaded: ${file.name}`;
  ui.uploadNote.classList.remove('warn');
  await setSource({ name: file.name, buffer, audio: audioDataOf(buffer) });
}

async function recordMic(seconds: number): Promise<void> {
  const stream = await navigator.mediaDevices.getUserMedia({
    audio: { echoCancellation: false, noiseSuppression: false, autoGainControl: false },
  });
  const rec = new MediaRecorder(stream);
  const chunks: Blob[] = [];
  rec.ondataavailable = (e) => chunks.push(e.data);
  const done = new Promise<void>((r) => {
    rec.onstop = () => r();
  });
  rec.start();
  for (let s = seconds; s > 0; s--) {
    ui.micRecord.textContent = `● ${s} s`;
    await new Promise((r) => setTimeout(r, 1000));
  }
  rec.stop();
  await done;
  for (const t of stream.getTracks()) t.stop();
  ui.micRecord.textContent = 'Record 5 s';
  const buffer = await decode(await new Blob(chunks).arrayBuffer(), 'microphone recording');
  ui.phonesSource.value = 'auto';
  showSourceInMenu('Your recording');
  await setSource({ name: 'Your recording', buffer, audio: audioDataOf(buffer) });
}

function setLiveButton(on: boolean): void {
  ui.micLive.setAttribute('aria-pressed', String(on));
  ui.micLive.textContent = on ? '■ Stop live' : 'Live';
  ui.micLevel.hidden = !on;
  ui.liveLag.hidden = !on;
  ui.liveLag.value = on ? 'lag: measuring' : '';
  // The take's playback waits while the microphone drives the figure.
  if (on) ui.play.disabled = true;
}

async function toggleLive(): Promise<void> {
  if (live.running) {
    live.stop();
    setLiveButton(false);
    say('Live mode stopped.');
    showTakes();
    return;
  }
  greeting.end();
  player.pause();
  setPlayButton(false);
  const model = (ui.model.value === 'recorded' ? 'ctplhmm' : ui.model.value) as ModelChoice;
  if (!status?.transcription.ok) {
    say('Live mode needs the phone recognizer (models/phones.onnx), which is not in this build.', true);
    return;
  }
  setLiveButton(true);
  plots?.message(
    'Live mode: the character follows the microphone; curves are plotted for loaded or recorded sounds only.',
  );
  // One figure without a clip: the live frames go straight on its rig.
  view.setTakes([]);
  player.setMixers([]);
  try {
    await live.start({
      model,
      seed: seedValue(),
      expressiveness: expressiveness(),
      rig: () => view.rigs()[0],
      onStatus: (text) => say(text),
    });
  } catch (e) {
    setLiveButton(false);
    showTakes();
    throw e;
  }
}

// ---------- playback ----------
function updateTime(t: number): void {
  ui.time.value = `${t.toFixed(2)} / ${player.duration.toFixed(2)} s`;
  if (document.activeElement !== ui.scrub) ui.scrub.value = String(t);
  plots?.setTime(t);
}
player.onTime = updateTime;
player.onEnded = () => setPlayButton(false);
function setPlayButton(on: boolean): void {
  ui.play.setAttribute('aria-pressed', String(on));
  ui.play.textContent = on ? '❚❚ Pause' : greeting.active ? '▶ Play with sound' : '▶ Play';
}

// ---------- events ----------
const guard = (fn: () => Promise<void>) => () => {
  fn().catch((e) => say((e as Error).message, true));
};
ui.loadSample.addEventListener(
  'click',
  guard(async () => {
    const info = samples.find((s) => s.id === ui.sample.value);
    if (info) await loadSample(info);
  }),
);
ui.sample.addEventListener('change', () => {
  ui.loadSample.disabled = ui.sample.value === '';
  if (ui.sample.value !== '') ui.loadSample.click();
});
ui.alertClose.addEventListener('click', () => {
  ui.alert.hidden = true;
});
ui.upload.addEventListener(
  'change',
  guard(async () => {
    const f = ui.upload.files?.[0];
    if (f) await loadFile(f);
  }),
);
ui.micRecord.addEventListener(
  'click',
  guard(() => recordMic(5)),
);
ui.micLive.addEventListener('click', guard(toggleLive));
ui.model.addEventListener('change', guard(makeTakes));
ui.model2.addEventListener('change', guard(makeTakes));
ui.compare.addEventListener('change', guard(makeTakes));
for (const el of [ui.model, ui.model2, ui.compare]) el.addEventListener('change', showExpressiveness);
ui.expressiveness.addEventListener('input', showExpressiveness);
// Re-synthesize once the visitor lets go (a drag fires many 'input' events, one 'change').
ui.expressiveness.addEventListener('change', guard(makeTakes));
ui.phonesSource.addEventListener('change', guard(analyse));
ui.seed.addEventListener('change', guard(makeTakes));
ui.newTake.addEventListener(
  'click',
  guard(async () => {
    ui.seed.value = String((seedValue() + 1) % 4294967296);
    await makeTakes();
  }),
);
ui.play.addEventListener(
  'click',
  guard(async () => {
    // During the muted greeting Play means: hear it.
    if (greeting.active) {
      await greeting.withSound();
      setPlayButton(player.isPlaying);
    } else if (player.isPlaying) {
      player.pause();
      setPlayButton(false);
    } else {
      await player.play();
      setPlayButton(player.isPlaying);
    }
  }),
);
ui.loop.addEventListener('change', () => player.setLoop(ui.loop.checked));
ui.scrub.addEventListener('input', () => player.seek(Number(ui.scrub.value)));
/** The export writers load on first use, not with the page. */
const exporters = () => import('./exports.ts');
ui.exports.bvh.addEventListener(
  'click',
  guard(async () => {
    const t = takes[0];
    if (!t) return;
    const { bvhText, download, takeFileName } = await exporters();
    // The shoulders and arms as the figure plays them (the rules, with the take's gain).
    const arms = shoulderArmMotion(t.motion, analysis?.features ?? null, { gain: t.expressiveness });
    download(bvhText(t.motion, arms), takeFileName(t, 'bvh'), 'text/plain');
  }),
);
ui.exports.textgrid.addEventListener(
  'click',
  guard(async () => {
    const a = analysis;
    if (!a) return;
    const { download, textGridText } = await exporters();
    download(textGridText(a.phones, a.duration), 'laugh-phones.TextGrid', 'text/plain');
  }),
);
ui.exports.json.addEventListener(
  'click',
  guard(async () => {
    const t = takes[0];
    const a = analysis;
    if (!t || !a) return;
    const { curvesJson, download, takeFileName } = await exporters();
    const json = curvesJson({ ...t, phones: a.phones, features: a.features });
    download(json, takeFileName(t, 'json'), 'application/json');
  }),
);
ui.exports.gltf.addEventListener(
  'click',
  guard(async () => {
    const { root, clip } = view.primary();
    if (!clip) return;
    const { download, gltfBinary, takeFileName } = await exporters();
    // The file gets the figure's own (standard) materials, not the cheap shading of a reduced quality.
    const shadows = view.stage.simpleShading;
    if (shadows) view.stage.setQuality({ ...quality.current, shadows: true });
    const glb = await busy('exporting glTF', () => gltfBinary(root, clip)).finally(() => {
      if (shadows) view.stage.setQuality(quality.current);
    });
    download(glb, takeFileName(takes[0], 'glb'), 'model/gltf-binary');
  }),
);
ui.exports.webm.addEventListener(
  'click',
  guard(async () => {
    // The muxer loads on first use, not with the page.
    const video = await import('./video-export.ts');
    if (video.offlineVideoSupported()) {
      await exportOfflineVideo(video.renderWebmOffline);
      return;
    }
    // No WebCodecs: recorded while it plays, at the screen's frame rate.
    const { download, recordWebm, takeFileName } = await exporters();
    setPlayButton(true);
    const blob = await busy('recording video (plays once)', () => recordWebm(ui.canvas, player));
    setPlayButton(false);
    download(blob, takeFileName(takes[0], 'webm'), 'video/webm');
  }),
);
/** Renders the take frame by frame at 30 fps at full quality, with its sound, and downloads it. */
async function exportOfflineVideo(
  renderWebmOffline: typeof import('./video-export.ts').renderWebmOffline,
): Promise<void> {
  greeting.end();
  player.pause();
  setPlayButton(false);
  const at = player.time;
  exporting = true;
  view.stage.setQuality({ pixelRatio: 1, shadows: true });
  try {
    const out = await busy('rendering video', () =>
      renderWebmOffline({
        duration: player.duration,
        canvas: ui.canvas,
        audio: source?.buffer ?? null,
        render: (t, dt) => {
          player.seek(t);
          view.frame(dt);
        },
        onProgress: (f) => progress(`rendering video ${Math.round(f * 100)}%`, f),
      }),
    );
    const { download, takeFileName } = await exporters();
    download(out.blob, takeFileName(takes[0], 'webm'), 'video/webm');
    say(
      `Video: ${out.frames} frames at ${out.fps} fps, ${out.width}×${out.height} (${out.codec}, Opus sound), rendered frame by frame at full quality${view.software ? ' (no antialiasing: software GL)' : ''}.`,
    );
  } finally {
    exporting = false;
    view.stage.setQuality(quality.current);
    player.seek(at);
    dirty = true;
  }
}

ui.bundle.addEventListener(
  'change',
  guard(async () => {
    const f = ui.bundle.files?.[0];
    if (!f) return;
    const next = await busy('loading models', async () => client().loadBundle(await f.text(), f.name));
    status = next;
    if (ui.model.value === 'recorded' && next.models.length > 0) ui.model.value = 'ctplhmm';
    applyStatus();
    await makeTakes();
  }),
);
ui.avatar.addEventListener(
  'change',
  guard(async () => {
    const f = ui.avatar.files?.[0];
    if (!f) return;
    const { unknown, ...options } = parseAvatarMap(ui.avatarMap.value);
    const avatar = await busy('loading avatar', async () =>
      loadAvatar(await f.arrayBuffer(), f.name, options),
    );
    view.setAvatar(avatar);
    ui.avatarFacing.disabled = false;
    ui.avatarFacing.options[0].textContent = detectedFacingLabel(avatar);
    ui.avatarFacing.value = 'auto';
    showTakes();
    showAvatar(f.name, unknown);
  }),
);
/** The status and the note under the avatar controls: how it stands, what the laugh drives. */
function showAvatar(name: string, unknown: string[] = []): void {
  const a = view.currentAvatar;
  if (!a) return;
  const d = describeAvatar(a);
  const ignored = unknown.length ? `; not a bone role or face shape, ignored: ${unknown.join(', ')}` : '';
  ui.avatarNote.textContent = `${d.pose}. ${d.face}${ignored}.`;
  say(`${name}: ${d.pose}; ${d.bones}; ${d.face}.`);
}
ui.avatarFacing.addEventListener('change', () => {
  view.setAvatarYaw(facingChoice(ui.avatarFacing.value));
  showTakes();
  showAvatar(view.avatarName ?? 'avatar');
});
ui.avatarReset.addEventListener('click', () => {
  // The file box no longer holds what is shown (and the same file can be chosen again).
  ui.avatar.value = '';
  view.setAvatar(null);
  ui.avatarFacing.disabled = true;
  ui.avatarNote.textContent = '';
  showTakes();
  say('Back to our character.');
});
window.addEventListener('keydown', (e) => {
  const tag = (e.target as HTMLElement).tagName;
  if (e.key === ' ' && !['INPUT', 'SELECT', 'BUTTON', 'TEXTAREA'].includes(tag)) {
    e.preventDefault();
    ui.play.click();
  }
});

// ---------- render loop ----------
function resize(): void {
  const r = ui.canvas.parentElement!.getBoundingClientRect();
  view.stage.resize(Math.max(1, Math.round(r.width)), Math.max(1, Math.round(r.height)));
  dirty = true;
  plots?.resize();
}
new ResizeObserver(resize).observe(ui.canvas.parentElement!);
resize();
let lastFrame = performance.now();
let lastShown = -1;
/** Steps the pixel ratio and shadows down when frames are slow (software GL), and back up. */
const quality = new QualityGovernor(qualityLevels(globalThis.devicePixelRatio || 1));
// The first paint at the lowest level (lowest pixel ratio, no shadows: fewer and smaller shaders for
// the GPU process to compile before the first frame can be shown); the governor steps up as soon as
// frames are fast (on software GL it would settle there anyway).
let qualityGoverned = false;
quality.level = quality.levels.length - 1;
view.stage.setQuality(quality.current);
showQuality();
// After the quality is set: the programs compiled are those of the first frame's state.
performance.mark('laugh:compile-start');
view.stage.renderer
  .compileAsync(view.stage.scene, view.stage.camera)
  .catch(() => {})
  .finally(() => {
    shadersReady = true;
    performance.mark('laugh:shaders-ready');
  });
/** Main-thread milliseconds of the last 240 rendered frames (bench). */
const renderTimes: number[] = [];
view.stage.renderer.setAnimationLoop(() => {
  const now = performance.now();
  if (exporting) return;
  // The next animation frame starts after the compositor has taken the first one (the bench's figure).
  if (firstFrameMarked && !firstFramePresented) {
    firstFramePresented = true;
    performance.mark('laugh:first-frame-presented');
    firstFrameShown();
  }
  if (!mayRender) {
    if (!(shadersReady && (takes.length > 0 || !greetPending)) && now - loopStart < 10_000) return;
    mayRender = true;
  }
  const dt = (now - lastFrame) / 1000;
  lastFrame = now;
  const liveFrame = live.running && live.tick();
  const t = live.running ? -1 : player.tick();
  if (live.running) {
    ui.micLevel.value = Math.max(-60, live.levelDb);
    if (Number.isFinite(live.lagMs))
      ui.liveLag.value = `${Math.round(live.lagMs)} ms behind (audio clock ${Math.round(live.contextLagMs)} ms)`;
  }
  const playing = player.isPlaying && !greeting.active;
  if (ui.play.getAttribute('aria-pressed') !== String(playing)) setPlayButton(playing);
  // A paused, unchanged picture is not redrawn: software GL frames are expensive (see the bench).
  if (!dirty && !liveFrame && t === lastShown) return;
  dirty = false;
  lastShown = t;
  const r0 = performance.now();
  view.frame(dt);
  if (liveFrame) live.rendered();
  renderTimes.push(performance.now() - r0);
  if (renderTimes.length === 1) {
    performance.measure('laugh:first-render', { start: r0 });
    $('stage').classList.remove('loading');
  }
  const q = quality.frame(now);
  if (q) {
    qualityGoverned = true;
    view.stage.setQuality(q);
    dirty = true;
    showQuality();
  }
  if (renderTimes.length > 240) renderTimes.shift();
  // The first frame of the laugh in motion: playing, the figure turned away from its rest pose.
  const offset = firstFrameMarked || !player.isPlaying ? 0 : view.poseOffsetDeg();
  if (offset > 0.1) {
    firstFrameMarked = true;
    performance.mark('laugh:first-animated-frame', { detail: { poseOffsetDeg: offset, time: t } });
  }
});

/** Says when the governor draws below full quality (software GL), and that exports are not affected. */
function showQuality(): void {
  const q = quality.current;
  const reduced = quality.level > 0;
  ui.qualityNote.hidden = !reduced && !view.software;
  // Short over the stage (it must not cover the figure, also on a phone); the details in its title.
  const soft = view.software ? ', software GL' : '';
  ui.qualityNote.textContent = reduced
    ? `Reduced quality: pixel ratio ${q.pixelRatio}${q.shadows ? '' : ', no shadows'}${soft}`
    : 'Software GL: no antialiasing';
  const what = [
    `pixel ratio ${q.pixelRatio}`,
    q.shadows ? 'shadows on' : 'no shadows, simple shading',
    ...(view.software ? ['no antialiasing (software GL)'] : []),
  ].join(', ');
  ui.qualityNote.title = !reduced
    ? `Drawn in software: ${what}; videos are drawn at full quality, without antialiasing.`
    : qualityGoverned
      ? `Reduced quality to keep up on this machine: ${what}; videos are drawn at full quality.`
      : `Reduced quality for a quick start: ${what}, stepping up while frames keep up; videos are drawn at full quality.`;
}

// ---------- start ----------
async function start(): Promise<void> {
  showExpressiveness();
  // The index and the first sample's files are preloaded by the HTML (vite.config.ts preloadGreeting).
  try {
    const idx = (await (await fetch('samples/index.json')).json()) as { samples: SampleInfo[] };
    samples = idx.samples;
  } catch {
    samples = [];
    say('No samples in this build (run src/cli/make-demo-samples.ts).', true);
  }
  ui.sample.replaceChildren(
    ...samples.map((s) => {
      const o = document.createElement('option');
      o.value = s.id;
      o.textContent = s.title;
      return o;
    }),
  );
  // Greet first: the sample's recorded motion needs no model, so it plays while the models load.
  try {
    if (samples[0]) await loadSample(samples[0], true);
  } finally {
    greetPending = false;
  }
  if (takes.length === 0) firstFrameShown();
  await firstFrame;
  // Then the rest of the page: the panels' code on this thread while the worker starts, fetches the
  // models and analyses the greeting (the bundle's download overlaps the analysis).
  const panels = startPanels();
  const models = loadStatus();
  if (source && source === greetedSource) await analyse();
  await panels;
  await models;
  // The models' take replaces the greeting's, unless the visitor has chosen another sound meanwhile.
  if (source && source === greetedSource && !takes.some((t) => t.model !== 'recorded')) await makeTakes();
}

/** What the first frame does not need: the model menus, the plots and phone editor, the Make-it-laugh panel. */
async function startPanels(): Promise<void> {
  ui.plots.textContent = 'Loading the plots…';
  const [, plotsModule, editorModule, laughModule] = await Promise.all([
    listModelKinds(),
    import('./plots.ts'),
    import('./phone-editor.ts'),
    import('./make-laugh-panel.ts'),
  ]);
  applyStatus();
  showExpressiveness();
  ui.plots.textContent = '';
  plots = new plotsModule.Plots(ui.plots);
  plots.onSeek = (t) => player.seek(t);
  phoneEditor = editorModule.mountPhoneEditor($('phone-editor'), plots, {
    phones: () => analysis?.phones ?? null,
    setPhones: (p) => {
      if (analysis) analysis.phones = p;
    },
    resynthesize: () => makeTakes(),
    exportTextGrid: () => $('export-textgrid').click(),
    player,
    onPlayState: (playing) => setPlayButton(playing),
  });
  if (live.running)
    plots.message(
      'Live mode: the character follows the microphone; curves are plotted for loaded or recorded sounds only.',
    );
  else showPlots();
  makeLaugh = laughModule.mountMakeLaughPanel($('make-laugh'), makeLaughHooks);
}

const makeLaughHooks: import('./make-laugh-panel.ts').MakeLaughHooks = {
  async play(laugh) {
    const samples = laugh.audio.channels[0];
    const buffer = audio().createBuffer(1, samples.length, laugh.audio.sampleRate);
    buffer.copyToChannel(samples as Float32Array<ArrayBuffer>, 0);
    ui.seed.value = String(laugh.seed);
    ui.phonesSource.value = 'given';
    showSourceInMenu(laugh.name);
    const planned = { phones: laugh.phones, features: laugh.features };
    await setSource({ name: laugh.name, buffer, audio: laugh.audio, givenPhones: laugh.phones, planned });
    await player.play();
    setPlayButton(player.isPlaying);
  },
  fail: (message) => say(message, true),
};

/** For tests and benchmarks: read-only handles on the page's state. */
const ready = start().catch((e) => say((e as Error).message, true));
Object.assign(globalThis, {
  laughDemo: {
    ready,
    view,
    player,
    get takes() {
      return takes;
    },
    get analysis() {
      return analysis;
    },
    get status() {
      return status;
    },
    get live() {
      return live;
    },
    greeting,
    get plots() {
      return plots;
    },
    get makeLaugh() {
      return makeLaugh;
    },
    get phoneEditor() {
      return phoneEditor;
    },
    renderTimes,
    /** The render quality the governor chose (pixel ratio, shadows). */
    get quality() {
      return { ...quality.current, level: quality.level };
    },
  },
});

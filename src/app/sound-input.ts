import type { AudioData } from '../core/types.ts';
import { synthesizeFace } from '../face/synthesize-face.ts';
import { readLaughTextGrid } from '../formats/laugh-textgrid.ts';
import { readMotionCsv } from '../formats/motion-csv.ts';
import { ui } from './page-dom.ts';
import { audio, firstFrame, player, type SampleInfo, state } from './page-state.ts';
import { guard, showSourceInMenu } from './status-notes.ts';
import { setSource, showTakes } from './takes.ts';
import { greeting } from './transport.ts';

// The sounds the page takes in: a sample (its sound, TextGrid and recorded motion), an uploaded file
// decoded by the browser, or 5 s recorded from the microphone.

export function audioDataOf(buffer: AudioBuffer): AudioData {
  const channels: Float32Array[] = [];
  for (let c = 0; c < buffer.numberOfChannels; c++) channels.push(buffer.getChannelData(c).slice());
  return { sampleRate: buffer.sampleRate, channels };
}

export async function decode(bytes: ArrayBuffer, name: string): Promise<AudioBuffer> {
  try {
    return await audio().decodeAudioData(bytes);
  } catch (e) {
    throw new Error(
      `${name}: the browser could not decode this audio (${(e as Error).message || 'unknown format'})`,
    );
  }
}

export async function loadSample(info: SampleInfo, greet = false): Promise<void> {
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
    state.takes = [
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
    if (state.source || state.takes[0]?.motion !== recorded) return;
    const src = { name: info.title, buffer, audio: audioDataOf(buffer), givenPhones: phones, recorded };
    state.source = src;
    state.greetedSource = src;
    player.attachAudio(buffer);
    ui.scrub.max = String(player.duration);
    greeting.showPrompt();
    return;
  }
  const buffer = await decode(wav, info.wav);
  await setSource({ name: info.title, buffer, audio: audioDataOf(buffer), givenPhones: phones, recorded });
}

export async function loadFile(file: File): Promise<void> {
  let buffer: AudioBuffer;
  try {
    buffer = await decode(await file.arrayBuffer(), file.name);
  } catch (e) {
    // The file box would otherwise show the bad file's name as if it were loaded.
    ui.upload.value = '';
    const kept = state.source ? `; kept ${state.source.name}` : '';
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

export async function recordMic(seconds: number): Promise<void> {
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

/** The sample menu, the file box and Record 5 s. */
export function installSoundInputs(): void {
  ui.loadSample.addEventListener(
    'click',
    guard(async () => {
      const info = state.samples.find((s) => s.id === ui.sample.value);
      if (info) await loadSample(info);
    }),
  );
  ui.sample.addEventListener('change', () => {
    ui.loadSample.disabled = ui.sample.value === '';
    if (ui.sample.value !== '') ui.loadSample.click();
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
}

/**
 * The perceptual-study page (paper section 4.2): consent, optional age and gender, then one trial per
 * sample: its stimuli (a pair side by side, or one clip) on our character, played on the audio clock;
 * the design's questions (drawn by its renderer, designs/) unlock once the clip has been watched to
 * the end; replay as often as wanted. Progress is
 * kept on the server (the token in localStorage lets a reload resume). Everything is served by the
 * study server; nothing is downloaded from elsewhere.
 */
import { AudioClockedPlayer } from '../../render/audio-clocked-player.ts';
import { QualityGovernor, qualityLevels } from '../../render/quality-governor.ts';
import type { Gender } from '../../study/api-schemas.ts';
import { ApiError, api, type ClientTrial, type StudyInfo } from './api-client.ts';
import { getRenderer } from './designs/index.ts';
import type { QuestionRenderer } from './designs/renderer.ts';
import { loadTrial } from './stimuli.ts';
import { StudyScene } from './study-scene.ts';
import './study.css';

const $ = <T extends HTMLElement>(id: string): T => document.getElementById(id) as T;
const screens = ['consent', 'about', 'trial', 'thanks'] as const;
type Screen = (typeof screens)[number];

let info: StudyInfo;
let renderer: QuestionRenderer;
let token: string | null = null;
let trials: ClientTrial[] = [];
let current = 0;
let ctx: AudioContext | null = null;
let player: AudioClockedPlayer | null = null;
let scene: StudyScene | null = null;
let watched = false;
let plays = 0;
let trialStart = 0;
let dirty = true;
let lastShown = -1;
const tokenKey = () => `laughmotion-study:${info.name}`;

function show(s: Screen): void {
  for (const x of screens) $(`screen-${x}`).hidden = x !== s;
  const heading = document.querySelector<HTMLElement>(`#screen-${s} h2`);
  if (heading) {
    heading.tabIndex = -1;
    heading.focus({ preventScroll: true });
  }
  state.screen = s;
}

function error(msg: string | null): void {
  const e = $('error');
  e.hidden = !msg;
  e.textContent = msg ?? '';
}

const guard =
  (fn: () => Promise<void>) =>
  (ev?: Event): void => {
    ev?.preventDefault();
    error(null);
    fn().catch((e) => error(e instanceof ApiError || e instanceof Error ? e.message : String(e)));
  };

function setProgress(): void {
  $('progress-box').hidden = false;
  const p = $<HTMLProgressElement>('progress');
  p.max = trials.length;
  p.value = current;
  $('progress-text').textContent = `Clip ${Math.min(current + 1, trials.length)} of ${trials.length}`;
}

function audio(): { ctx: AudioContext; player: AudioClockedPlayer } {
  if (!ctx) {
    ctx = new AudioContext();
    player = new AudioClockedPlayer(ctx);
    player.onEnded = () => {
      watched = true;
      updateGate();
      setPlay(false);
    };
  }
  return { ctx, player: player! };
}

function setPlay(playing: boolean): void {
  const b = $<HTMLButtonElement>('play');
  b.textContent = playing ? '❚❚ Pause' : plays > 0 ? '↻ Play again' : '▶ Play';
  b.setAttribute('aria-pressed', String(playing));
}

// ---------- questions ----------
const form = () => $<HTMLFormElement>('questions');
const answers = () => renderer.read(form(), info);

/** One badge per figure (e.g. A, B), centred above the figure it names. */
function placeBadges(t: ClientTrial | undefined): void {
  const box = $('side-labels');
  const labels = t ? renderer.figureLabels(t) : [];
  box.hidden = labels.length === 0;
  if (box.hidden || !scene) return;
  const xs = scene.figureCentresPx($('canvas').clientWidth);
  if (box.children.length !== labels.length)
    box.replaceChildren(...labels.map(() => document.createElement('span')));
  labels.forEach((l, i) => {
    const span = box.children[i] as HTMLElement;
    span.textContent = l;
    span.style.left = `${xs[i] ?? 0}px`;
  });
}

function updateGate(): void {
  for (const i of document.querySelectorAll<HTMLInputElement>('#questions input')) i.disabled = !watched;
  $('questions').classList.toggle('locked', !watched);
  const what = info.watchTarget;
  $('watch-note').textContent = watched
    ? `You can play it again as often as you like.${answers() ? '' : ' Answer every question to continue.'}`
    : `Press Play and watch ${what} to the end; then the questions open.`;
  $<HTMLButtonElement>('next').disabled = !watched || !answers();
}

// ---------- trials ----------
async function startTrial(i: number): Promise<void> {
  current = i;
  setProgress();
  if (i >= trials.length) return finish();
  show('trial');
  const t = trials[i];
  $('trial-title').textContent = `Clip ${i + 1} of ${trials.length}`;
  $('next').textContent = i === trials.length - 1 ? 'Finish' : 'Next';
  placeBadges(undefined);
  watched = false;
  plays = 0;
  setPlay(false);
  renderer.build(form(), info, t, updateGate);
  updateGate();
  const { ctx, player } = audio();
  player.pause();
  $<HTMLButtonElement>('play').disabled = true;
  $('loading').hidden = false;
  try {
    const loaded = await loadTrial(ctx, t);
    scene!.setTakes(loaded.motions.map((motion) => ({ motion, face: loaded.face })));
    player.setMixers(scene!.mixers);
    const dur = Math.max(loaded.audio.duration, ...loaded.motions.map((m) => m.streams[0].length / m.fps));
    player.setAudio(loaded.audio, dur);
    placeBadges(t);
    dirty = true;
  } finally {
    $('loading').hidden = true;
  }
  $<HTMLButtonElement>('play').disabled = false;
  trialStart = performance.now();
  state.trialReady = i;
}

async function togglePlay(): Promise<void> {
  const { player } = audio();
  if (player.isPlaying) {
    player.pause();
    setPlay(false);
    return;
  }
  if (player.time >= player.duration - 1e-3) player.seek(0);
  plays++;
  await player.play();
  setPlay(true);
}

async function submitTrial(): Promise<void> {
  const a = answers();
  if (!watched || !a || !token) return;
  const t = trials[current];
  $<HTMLButtonElement>('next').disabled = true;
  player?.pause();
  try {
    await api.respond(token, {
      trial: t.index,
      stimuli: t.stimuli.map((s) => s.id),
      answers: a,
      plays: Math.max(1, plays),
      elapsedMs: Math.round(performance.now() - trialStart),
    });
  } catch (e) {
    updateGate(); // Next again, so the participant can retry
    throw e;
  }
  await startTrial(current + 1);
}

async function finish(): Promise<void> {
  if (!token) return;
  const r = await api.finish(token);
  $('completion').hidden = false;
  $('completion-code').textContent = r.completionCode;
  $('progress-text').textContent = 'Done';
  localStorage.removeItem(tokenKey());
  player?.pause();
  show('thanks');
}

// ---------- start ----------
async function begin(): Promise<void> {
  info = await api.study();
  renderer = getRenderer(info.renderer);
  $('n-clips').textContent = String(info.trials);
  $('n-questions').textContent =
    info.questions.length === 1 ? 'one question' : `${info.questions.length} questions`;
  $('design-text').textContent = info.intro;
  $('simulated-note').hidden = !info.simulatedCorpus;
  scene = new StudyScene($<HTMLCanvasElement>('canvas'));
  startRenderLoop();
  const saved = localStorage.getItem(tokenKey());
  if (saved) {
    try {
      const s = await api.session(saved);
      token = saved;
      trials = s.trials;
      if (s.finished) {
        current = trials.length;
        setProgress();
        $('completion').hidden = !s.completionCode;
        $('completion-code').textContent = s.completionCode ?? '';
        show('thanks');
        return;
      }
      const done = new Set(s.answered);
      await startTrial(
        trials.findIndex((t) => !done.has(t.index)) === -1
          ? trials.length
          : trials.findIndex((t) => !done.has(t.index)),
      );
      return;
    } catch {
      localStorage.removeItem(tokenKey());
    }
  }
  show('consent');
}

$<HTMLInputElement>('consent').addEventListener('change', (e) => {
  $<HTMLButtonElement>('consent-next').disabled = !(e.target as HTMLInputElement).checked;
});
$('consent-next').addEventListener('click', () => {
  audio(); // created on a user gesture, so the browser lets it play
  show('about');
});
$('age').addEventListener('input', () => {
  $('age-error').hidden = true;
});
$('about-form').addEventListener(
  'submit',
  guard(async () => {
    const ageText = $<HTMLInputElement>('age').value.trim();
    const age = ageText === '' ? null : Number(ageText);
    const bad = age !== null && (!Number.isInteger(age) || age < 12 || age > 110);
    $('age-error').hidden = !bad;
    if (bad) return;
    const gender = ($<HTMLSelectElement>('gender').value || null) as Gender | null;
    const s = await api.createSession({ consent: true, age, gender });
    token = s.token;
    trials = s.trials;
    localStorage.setItem(tokenKey(), token);
    await startTrial(0);
  }),
);
$('play').addEventListener('click', guard(togglePlay));
$('next').addEventListener('click', guard(submitTrial));
window.addEventListener('keydown', (e) => {
  const tag = (e.target as HTMLElement).tagName;
  if (state.screen === 'trial' && e.key === ' ' && !['INPUT', 'SELECT', 'BUTTON', 'TEXTAREA'].includes(tag)) {
    e.preventDefault();
    $('play').click();
  }
});

function startRenderLoop(): void {
  const canvas = $<HTMLCanvasElement>('canvas');
  const resize = () => {
    const r = canvas.parentElement!.getBoundingClientRect();
    scene!.stage.resize(Math.max(1, Math.round(r.width)), Math.max(1, Math.round(r.height)));
    if (state.screen === 'trial' && state.trialReady === current) placeBadges(trials[current]);
    dirty = true;
  };
  new ResizeObserver(resize).observe(canvas.parentElement!);
  resize();
  const quality = new QualityGovernor(qualityLevels(globalThis.devicePixelRatio || 1));
  scene!.stage.renderer.setAnimationLoop(() => {
    if (state.screen !== 'trial') return;
    const t = player ? player.tick() : 0;
    if (player && $('play').getAttribute('aria-pressed') !== String(player.isPlaying))
      setPlay(player.isPlaying);
    if (!dirty && t === lastShown) return;
    dirty = false;
    lastShown = t;
    scene!.render();
    const q = quality.frame(performance.now());
    if (q) {
      scene!.stage.setQuality(q);
      dirty = true;
    }
  });
}

/** Read-only handles for the e2e test. */
const state = {
  screen: 'consent' as Screen,
  trialReady: -1,
  get watched() {
    return watched;
  },
  get player() {
    return player;
  },
  get trials() {
    return trials;
  },
  ready: Promise.resolve() as Promise<void>,
};
state.ready = begin().catch((e) => error((e as Error).message));
Object.assign(globalThis, { laughStudy: state });

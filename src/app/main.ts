import { installAvatarControls } from './avatar-controls.ts';
import { installExportButtons } from './export-buttons.ts';
import { installLiveControls, LIVE_PLOTS_NOTE } from './live-controls.ts';
import {
  applyStatus,
  installModelControls,
  listModelKinds,
  loadStatus,
  showExpressiveness,
} from './model-controls.ts';
import { $, ui } from './page-dom.ts';
import {
  audio,
  firstFrame,
  firstFrameShown,
  live,
  player,
  type SampleInfo,
  state,
  view,
} from './page-state.ts';
import { quality, renderTimes, startRenderLoop } from './render-loop.ts';
import { installSoundInputs, loadSample } from './sound-input.ts';
import { installAlert, say, showSourceInMenu } from './status-notes.ts';
import { analyse, makeTakes, setSource, showPlots } from './takes.ts';
import { greeting, installTransport, setPlayButton } from './transport.ts';
import './styles.css';

/**
 * The demo page: inputs -> worker pipeline -> clips on one or two figures, audio-clocked playback, plots, exports.
 * The first frame needs only the stage, one figure and the greeting's recorded motion (its files fetched by
 * index.html while this script loads); the worker, the models, the plots, the phone editor, the Make-it-laugh
 * panel and the exports load after that frame is on screen (startPanels).
 */

installTransport();
installSoundInputs();
installAlert();
installLiveControls();
installModelControls();
installExportButtons();
installAvatarControls();
startRenderLoop();

async function start(): Promise<void> {
  showExpressiveness();
  // The index and the first sample's files are preloaded by the HTML (vite.config.ts preloadGreeting).
  try {
    const idx = (await (await fetch('samples/index.json')).json()) as { samples: SampleInfo[] };
    state.samples = idx.samples;
  } catch {
    state.samples = [];
    say('No samples in this build (run src/cli/make-demo-samples.ts).', true);
  }
  ui.sample.replaceChildren(
    ...state.samples.map((s) => {
      const o = document.createElement('option');
      o.value = s.id;
      o.textContent = s.title;
      return o;
    }),
  );
  // Greet first: the sample's recorded motion needs no model, so it plays while the models load.
  try {
    if (state.samples[0]) await loadSample(state.samples[0], true);
  } finally {
    state.greetPending = false;
  }
  if (state.takes.length === 0) firstFrameShown();
  await firstFrame;
  // Then the rest of the page: the panels' code on this thread while the worker starts, fetches the
  // models and analyses the greeting (the bundle's download overlaps the analysis).
  const panels = startPanels();
  const models = loadStatus();
  if (state.source && state.source === state.greetedSource) await analyse();
  await panels;
  await models;
  // The models' take replaces the greeting's, unless the visitor has chosen another sound meanwhile.
  if (
    state.source &&
    state.source === state.greetedSource &&
    !state.takes.some((t) => t.model !== 'recorded')
  )
    await makeTakes();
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
  state.plots = new plotsModule.Plots(ui.plots);
  state.plots.onSeek = (t) => player.seek(t);
  state.phoneEditor = editorModule.mountPhoneEditor($('phone-editor'), state.plots, {
    phones: () => state.analysis?.phones ?? null,
    setPhones: (p) => {
      if (state.analysis) state.analysis.phones = p;
    },
    resynthesize: () => makeTakes(),
    exportTextGrid: () => $('export-textgrid').click(),
    player,
    onPlayState: (playing) => setPlayButton(playing),
  });
  if (live.running) state.plots.message(LIVE_PLOTS_NOTE);
  else showPlots();
  state.makeLaugh = laughModule.mountMakeLaughPanel($('make-laugh'), makeLaughHooks);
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
      return state.takes;
    },
    get analysis() {
      return state.analysis;
    },
    get status() {
      return state.status;
    },
    get live() {
      return live;
    },
    greeting,
    get plots() {
      return state.plots;
    },
    get makeLaugh() {
      return state.makeLaugh;
    },
    get phoneEditor() {
      return state.phoneEditor;
    },
    renderTimes,
    /** The render quality the governor chose (pixel ratio, shadows). */
    get quality() {
      return { ...quality.current, level: quality.level };
    },
  },
});

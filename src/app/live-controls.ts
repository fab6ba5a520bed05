import { expressiveness } from './model-controls.ts';
import { ui } from './page-dom.ts';
import { live, player, state, view } from './page-state.ts';
import type { ModelChoice } from './pipeline-messages.ts';
import { guard, say, seedValue } from './status-notes.ts';
import { showTakes } from './takes.ts';
import { greeting, setPlayButton } from './transport.ts';

// The Live button: the microphone drives the figure (live.ts), with its level and lag beside the button.

/** The plots' note while live mode runs. */
export const LIVE_PLOTS_NOTE =
  'Live mode: the character follows the microphone; curves are plotted for loaded or recorded sounds only.';

export function setLiveButton(on: boolean): void {
  ui.micLive.setAttribute('aria-pressed', String(on));
  ui.micLive.textContent = on ? '■ Stop live' : 'Live';
  ui.micLevel.hidden = !on;
  ui.liveLag.hidden = !on;
  ui.liveLag.value = on ? 'lag: measuring' : '';
  // The take's playback waits while the microphone drives the figure.
  if (on) ui.play.disabled = true;
}

export async function toggleLive(): Promise<void> {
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
  if (!state.status?.transcription.ok) {
    say('Live mode needs the phone recognizer (models/phones.onnx), which is not in this build.', true);
    return;
  }
  setLiveButton(true);
  state.plots?.message(LIVE_PLOTS_NOTE);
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

/** At each animation frame of live mode: the microphone's level and the measured lag. */
export function showLiveReadings(): void {
  ui.micLevel.value = Math.max(-60, live.levelDb);
  if (Number.isFinite(live.lagMs))
    ui.liveLag.value = `${Math.round(live.lagMs)} ms behind (audio clock ${Math.round(live.contextLagMs)} ms)`;
}

export function installLiveControls(): void {
  ui.micLive.addEventListener('click', guard(toggleLive));
}

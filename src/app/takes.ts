import { checkLaughter } from '../analysis/laughter-check.ts';
import type { AudioFeatures, Motion } from '../core/types.ts';
import { setLiveButton } from './live-controls.ts';
import { applyStatus, expressiveness, loadStatus } from './model-controls.ts';
import { type Choice, client, type DemoTake, live, player, type Source, state, view } from './page-state.ts';
import { ui } from './page-dom.ts';
import type { ModelChoice } from './pipeline-messages.ts';
import { busy, progress, say, seedValue, showLaughCheck } from './status-notes.ts';
import { greeting, setPlayButton, updateTime } from './transport.ts';

// A sound's way to the figures: its analysis (in the worker, or a planned laugh's own), the takes of the
// chosen models (or the recorded motion), then their clips, labels and plots.

export async function setSource(src: Source): Promise<void> {
  greeting.end();
  setPlayButton(false);
  live.stop();
  setLiveButton(false);
  player.pause();
  // A new sound starts at its beginning (makeTakes keeps the playhead only for a new take).
  player.seek(0);
  state.source = src;
  applyStatus();
  await analyse();
}

export async function analyse(): Promise<void> {
  if (!state.source) return;
  const src = state.source;
  const useGiven = ui.phonesSource.value === 'given' && !!src.givenPhones;
  if (useGiven && src.planned) {
    const duration = src.buffer.duration;
    state.analysis = {
      features: src.planned.features,
      phones: src.planned.phones,
      phonesSource: 'planned',
      duration,
    };
    state.laughCheck = null;
    showLaughCheck();
    await makeTakes();
    return;
  }
  // Without a transcription model, an upload still gets its pitch and energy (the face follows them).
  const phones = useGiven ? src.givenPhones : state.status?.transcription.ok ? undefined : [];
  performance.mark('laugh:analysis-start');
  const pending = busy('analysing', () => client().analyze(src.audio, src.name, phones, progress));
  state.analysis = await pending;
  performance.mark('laugh:analysis-end');
  state.laughCheck = checkLaughter(state.analysis.features);
  showLaughCheck();
  await makeTakes();
}

function zeroMotion(duration: number): Motion {
  const n = Math.max(2, Math.round(duration * 125));
  return { fps: 125, streams: Array.from({ length: 6 }, () => new Float64Array(n)) };
}

async function makeTake(model: Choice, seed: number): Promise<DemoTake> {
  const a = state.analysis!;
  const features: AudioFeatures = a.features;
  // Before the models are loaded a sample greets with its recorded motion.
  if ((model === 'recorded' || !state.status) && state.source?.recorded) {
    const face = await client().face(a.phones, features, seed, a.duration);
    const motion = state.source!.recorded!;
    return { label: 'Recorded', model: 'recorded', seed, motion, face, hasMotion: true, expressiveness: 1 };
  }
  if (!state.status?.synthesis.ok || a.phones.length === 0 || model === 'recorded') {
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

export async function makeTakes(): Promise<void> {
  if (!state.analysis || !state.source) return;
  // Only the greeting plays before the models are loaded; anything the visitor chose waits for them.
  if (!state.status && state.source !== state.greetedSource) await loadStatus();
  const seed = seedValue();
  const choices: Choice[] = [ui.model.value as Choice];
  if (ui.compare.checked && !ui.model2.selectedOptions[0]?.disabled) choices.push(ui.model2.value as Choice);
  const wasPlaying = player.isPlaying;
  const wasMuted = player.muted;
  const at = player.time;
  try {
    state.takes = await busy('synthesizing', async () => {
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
    state.analysis.phonesSource === 'given'
      ? 'phones from the TextGrid'
      : state.analysis.phonesSource === 'planned'
        ? 'phones, pitch and energy planned'
        : 'phones transcribed automatically';
  say(
    `${state.source.name}: ${state.analysis.phones.length} phones (${phonesNote}); ${state.takes.map((t) => t.label).join(' vs ')}, seed ${seed}.`,
  );
  showLaughCheck();
  player.seek(Math.min(at, player.duration));
  if (wasPlaying) await player.play({ muted: wasMuted });
  if (
    state.takes.some((t) => t.model !== 'recorded') &&
    !performance.getEntriesByName('laugh:model-take').length
  )
    performance.mark('laugh:model-take');
}

/** Draws the latest plot data (once the plots have loaded). */
export function showPlots(): void {
  if (!state.plots || !state.plotData) return;
  const t1 = performance.now();
  state.plots.set(state.plotData);
  state.plots.setTime(player.time);
  performance.measure('laugh:plots', { start: t1 });
}

export function showTakes(): void {
  if (live.running) {
    // Live mode shows one figure without a clip (the live frames go on its rig).
    view.setTakes([]);
    live.rebind();
    state.dirty = true;
    return;
  }
  const duration = Math.max(
    state.source?.buffer.duration ?? 0,
    ...state.takes.map((t) => t.motion.streams[0].length / t.motion.fps),
  );
  const t0 = performance.now();
  const features = state.analysis?.features ?? null;
  view.setTakes(
    state.takes.map((t) => ({
      label: t.label,
      motion: t.motion,
      face: t.face,
      features,
      expressiveness: t.expressiveness,
    })),
  );
  performance.measure('laugh:clips', { start: t0 });
  state.dirty = true;
  player.setMixers(view.mixers);
  player.setAudio(state.source?.buffer ?? null, duration);
  ui.scrub.max = String(duration);
  ui.takeLabels.replaceChildren(
    ...(state.takes.length > 1 || view.avatarName ? state.takes : []).map((t, i) => {
      const s = document.createElement('span');
      s.textContent = i === 0 && view.avatarName ? `${t.label} · ${view.avatarName}` : t.label;
      return s;
    }),
  );
  state.plotData = {
    duration,
    takes: state.takes.filter((t) => t.hasMotion).map((t) => ({ label: t.label, motion: t.motion })),
    features: state.analysis?.features ?? null,
    phones: state.analysis?.phones ?? [],
    lowConfidence: state.analysis?.lowConfidence ?? [],
  };
  // Plots in their own task, so no single main-thread task builds clips and plots together.
  if (state.plots) setTimeout(showPlots, 0);
  const exportable = state.takes.length > 0;
  for (const b of Object.values(ui.exports)) b.disabled = !exportable;
  ui.exports.bvh.disabled = !state.takes[0]?.hasMotion;
  ui.play.disabled = duration <= 0;
  updateTime(0);
}

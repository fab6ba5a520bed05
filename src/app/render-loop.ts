import { QualityGovernor, qualityLevels } from '../render/quality-governor.ts';
import { showLiveReadings } from './live-controls.ts';
import { $, ui } from './page-dom.ts';
import { firstFrameShown, live, player, state, view } from './page-state.ts';
import { greeting, setPlayButton } from './transport.ts';

// The render loop: one frame per animation frame when the picture changes, the quality governor, and
// the marks of the first animated frame (the bench's figures).

const loopStart = performance.now();
let firstFrameMarked = false;
let firstFramePresented = false;
/**
 * The first render waits for the greeting's take (10 s at most): on software GL the compositor reads every
 * presented WebGL frame back (ReadPixels), and the first one waits for the GPU process to compile and
 * draw everything (seconds under load), holding the main thread, so a render before the greeting's
 * files have been read only delays them. The shaders compile meanwhile in the background (three's
 * compileAsync: KHR_parallel_shader_compile), so the first render is the first animated frame.
 */
let mayRender = false;
let shadersReady = false;
let lastFrame = 0;
let lastShown = -1;
/** Steps the pixel ratio and shadows down when frames are slow (software GL), and back up. */
export const quality = new QualityGovernor(qualityLevels(globalThis.devicePixelRatio || 1));
let qualityGoverned = false;
/** Main-thread milliseconds of the last 240 rendered frames (bench). */
export const renderTimes: number[] = [];

/** Sizes the stage to its box, sets the first (lowest) quality, compiles and starts the loop. */
export function startRenderLoop(): void {
  new ResizeObserver(resize).observe(ui.canvas.parentElement!);
  resize();
  lastFrame = performance.now();
  // The first paint at the lowest level (lowest pixel ratio, no shadows: fewer and smaller shaders for
  // the GPU process to compile before the first frame can be shown); the governor steps up as soon as
  // frames are fast (on software GL it would settle there anyway).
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
  view.stage.renderer.setAnimationLoop(() => {
    const now = performance.now();
    if (state.exporting) return;
    // The next animation frame starts after the compositor has taken the first one (the bench's figure).
    if (firstFrameMarked && !firstFramePresented) {
      firstFramePresented = true;
      performance.mark('laugh:first-frame-presented');
      firstFrameShown();
    }
    if (!mayRender) {
      if (!(shadersReady && (state.takes.length > 0 || !state.greetPending)) && now - loopStart < 10_000)
        return;
      mayRender = true;
    }
    const dt = (now - lastFrame) / 1000;
    lastFrame = now;
    const liveFrame = live.running && live.tick();
    const t = live.running ? -1 : player.tick();
    if (live.running) showLiveReadings();
    const playing = player.isPlaying && !greeting.active;
    if (ui.play.getAttribute('aria-pressed') !== String(playing)) setPlayButton(playing);
    // A paused, unchanged picture is not redrawn: software GL frames are expensive (see the bench).
    if (!state.dirty && !liveFrame && t === lastShown) return;
    state.dirty = false;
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
      state.dirty = true;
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
}

function resize(): void {
  const r = ui.canvas.parentElement!.getBoundingClientRect();
  view.stage.resize(Math.max(1, Math.round(r.width)), Math.max(1, Math.round(r.height)));
  state.dirty = true;
  state.plots?.resize();
}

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

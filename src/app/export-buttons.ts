import { shoulderArmMotion } from '../render/shoulder-rules.ts';
import { ui } from './page-dom.ts';
import { player, state, view } from './page-state.ts';
import { quality } from './render-loop.ts';
import { busy, guard, progress, say } from './status-notes.ts';
import { greeting, setPlayButton } from './transport.ts';

// The export buttons: BVH, glTF clip, JSON curves, TextGrid and the WebM video of the first take.

/** The export writers load on first use, not with the page. */
const exporters = () => import('./exports.ts');

export function installExportButtons(): void {
  ui.exports.bvh.addEventListener(
    'click',
    guard(async () => {
      const t = state.takes[0];
      if (!t) return;
      const { bvhText, download, takeFileName } = await exporters();
      // The shoulders and arms as the figure plays them (the rules, with the take's gain).
      const arms = shoulderArmMotion(t.motion, state.analysis?.features ?? null, { gain: t.expressiveness });
      download(bvhText(t.motion, arms), takeFileName(t, 'bvh'), 'text/plain');
    }),
  );
  ui.exports.textgrid.addEventListener(
    'click',
    guard(async () => {
      const a = state.analysis;
      if (!a) return;
      const { download, textGridText } = await exporters();
      download(textGridText(a.phones, a.duration), 'laugh-phones.TextGrid', 'text/plain');
    }),
  );
  ui.exports.json.addEventListener(
    'click',
    guard(async () => {
      const t = state.takes[0];
      const a = state.analysis;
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
      download(glb, takeFileName(state.takes[0], 'glb'), 'model/gltf-binary');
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
      download(blob, takeFileName(state.takes[0], 'webm'), 'video/webm');
    }),
  );
}

/** Renders the take frame by frame at 30 fps at full quality, with its sound, and downloads it. */
async function exportOfflineVideo(
  renderWebmOffline: typeof import('./video-export.ts').renderWebmOffline,
): Promise<void> {
  greeting.end();
  player.pause();
  setPlayButton(false);
  const at = player.time;
  state.exporting = true;
  view.stage.setQuality({ pixelRatio: 1, shadows: true });
  try {
    const out = await busy('rendering video', () =>
      renderWebmOffline({
        duration: player.duration,
        canvas: ui.canvas,
        audio: state.source?.buffer ?? null,
        render: (t, dt) => {
          player.seek(t);
          view.frame(dt);
        },
        onProgress: (f) => progress(`rendering video ${Math.round(f * 100)}%`, f),
      }),
    );
    const { download, takeFileName } = await exporters();
    download(out.blob, takeFileName(state.takes[0], 'webm'), 'video/webm');
    say(
      `Video: ${out.frames} frames at ${out.fps} fps, ${out.width}×${out.height} (${out.codec}, Opus sound), rendered frame by frame at full quality${view.software ? ' (no antialiasing: software GL)' : ''}.`,
    );
  } finally {
    state.exporting = false;
    view.stage.setQuality(quality.current);
    player.seek(at);
    state.dirty = true;
  }
}

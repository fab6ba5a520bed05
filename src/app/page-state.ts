import type { AudioData, AudioFeatures, Motion, PhoneSegment } from '../core/types.ts';
import type { LaughterCheck } from '../analysis/laughter-check.ts';
import type { FaceTrack } from '../face/face-shapes.ts';
import { AudioClockedPlayer } from '../render/audio-clocked-player.ts';
import { LiveSession } from './live.ts';
import type { MakeLaughPanel } from './make-laugh-panel.ts';
import { ui } from './page-dom.ts';
import type { PhoneEditor } from './phone-editor.ts';
import { PipelineClient } from './pipeline-client.ts';
import type { AnalysisResult, ModelChoice, PipelineStatus } from './pipeline-messages.ts';
import type { PlotData, Plots } from './plots.ts';
import { SceneView } from './scene-view.ts';

/**
 * What the demo page's modules share: the loaded sound, its analysis and takes, the stage, the player,
 * live mode and the pipeline worker. The stage is made after the page's HTML has been painted.
 */
export type Choice = ModelChoice | 'recorded';

export interface SampleInfo {
  id: string;
  title: string;
  wav: string;
  textGrid: string;
  motionCsv?: string;
  duration: number;
}

export interface Source {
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

/** Made on first need, after the first frame: a page's first AudioContext starts the browser's audio service. */
let audioContext: AudioContext | null = null;
export const audio = (): AudioContext => {
  audioContext ??= new AudioContext();
  return audioContext;
};
// The page's HTML is painted first (the stage says "Loading the character…"): the work below keeps this
// thread busy for a while. After the next paint, or 100 ms at most (no frames in a hidden tab).
await new Promise<void>((resolve) => {
  requestAnimationFrame(() => setTimeout(resolve, 0));
  setTimeout(resolve, 100);
});
export const view = new SceneView(ui.canvas);
export const player = new AudioClockedPlayer(audio);
/** The pipeline worker starts after the first frame: its start-up and the models' parse would share the cores with it. */
let pipeline: PipelineClient | null = null;
export const client = (): PipelineClient => {
  pipeline ??= new PipelineClient();
  return pipeline;
};
export const live = new LiveSession(audio);

export const state = {
  status: null as PipelineStatus | null,
  source: null as Source | null,
  analysis: null as AnalysisResult | null,
  /** The sound the page greeted with (played before the models were loaded). */
  greetedSource: null as Source | null,
  /** How much of the loaded sound looks like laughter (src/analysis/laughter-check.ts). */
  laughCheck: null as LaughterCheck | null,
  takes: [] as DemoTake[],
  samples: [] as SampleInfo[],
  /** Loaded after the first frame (startPanels); the latest data waits in plotData until then. */
  plots: null as Plots | null,
  plotData: null as PlotData | null,
  phoneEditor: null as PhoneEditor | null,
  makeLaugh: null as MakeLaughPanel | null,
  /** Until the greeting's take is made or has failed (or there is no sample to greet with). */
  greetPending: true,
  /** The video export draws the frames itself. */
  exporting: false,
  /** Set when the picture may have changed without the playhead moving (new take, avatar, resize). */
  dirty: true,
};

/**
 * Resolved once the first animated frame is on screen (or there is none to wait for, 10 s at most):
 * what the first frame does not need starts then (start()).
 */
let resolveFirstFrame: () => void = () => {};
export const firstFrame = new Promise<void>((resolve) => {
  resolveFirstFrame = resolve;
});
setTimeout(() => resolveFirstFrame(), 10_000);
export function firstFrameShown(): void {
  resolveFirstFrame();
}

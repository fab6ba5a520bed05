/** Test page for tests/analysis/live-browser.test.ts: drives src/analysis/live in Chromium. */
import {
  type LiveFrame,
  openMicrophone,
  startLiveFeatures,
} from '../../../src/analysis/live/live-features.ts';

type Row = [number, number, number, number, number];
const rows = (frames: LiveFrame[]): Row[] => frames.map((f) => [f.index, f.time, f.f0, f.strength, f.db]);

/** A WAV rendered through the worklet in an OfflineAudioContext at the file's own rate. */
async function runOffline(url: string, sampleRate: number): Promise<{ frames: Row[]; samples: number }> {
  const bytes = await (await fetch(url)).arrayBuffer();
  const probe = new OfflineAudioContext(1, 128, sampleRate);
  const buffer = await probe.decodeAudioData(bytes);
  const ctx = new OfflineAudioContext(1, buffer.length, sampleRate);
  const src = new AudioBufferSourceNode(ctx, { buffer });
  const frames: LiveFrame[] = [];
  await startLiveFeatures(ctx, src, (f) => frames.push(...f));
  src.start();
  await ctx.startRendering();
  await new Promise((r) => setTimeout(r, 300));
  return { frames: rows(frames), samples: buffer.length };
}

/** The (fake) microphone for `seconds`: frames, and how late each arrived after its sound. */
async function runMic(seconds: number): Promise<{
  frames: Row[];
  delays: number[];
  workletDelays: number[];
  sampleRate: number;
  latency: number;
}> {
  const ctx = new AudioContext();
  const stream = await openMicrophone();
  const frames: LiveFrame[] = [];
  const delays: number[] = [];
  const workletDelays: number[] = [];
  const live = await startLiveFeatures(ctx, stream, (batch) => {
    const now = ctx.currentTime;
    for (const f of batch) {
      frames.push(f);
      delays.push(now - f.contextTime);
      workletDelays.push(f.finalTime - f.contextTime);
    }
  });
  await ctx.resume();
  await new Promise((r) => setTimeout(r, seconds * 1000));
  live.stop();
  for (const t of stream.getTracks()) t.stop();
  await ctx.close();
  return {
    frames: rows(frames),
    delays,
    workletDelays,
    sampleRate: ctx.sampleRate,
    latency: live.latencySeconds,
  };
}

Object.assign(window, { runOffline, runMic });
document.title = 'ready';

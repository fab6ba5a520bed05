import type { AudioData } from '../core/types.ts';

/** Web Audio's AudioBuffer as the core's AudioData (the samples are copied). */
export function audioBufferToAudioData(buffer: AudioBuffer): AudioData {
  const channels: Float32Array[] = [];
  for (let c = 0; c < buffer.numberOfChannels; c++) channels.push(buffer.getChannelData(c).slice());
  return { sampleRate: buffer.sampleRate, channels };
}

/** Fetches and decodes an audio file (WAV, MP3, Ogg... whatever the browser decodes). */
export async function decodeAudioUrl(ctx: BaseAudioContext, url: string | URL): Promise<AudioBuffer> {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${String(url)}: HTTP ${r.status} ${r.statusText}`);
  try {
    return await ctx.decodeAudioData(await r.arrayBuffer());
  } catch (e) {
    throw new Error(`${String(url)}: the browser could not decode it (${(e as Error).message})`);
  }
}

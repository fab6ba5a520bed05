import { ArrayBufferTarget, Muxer } from 'webm-muxer';

/**
 * The take as a WebM video rendered offline: frame k shows the pose at k / fps whatever the time a
 * frame takes to draw (software GL draws a few frames a second), encoded with WebCodecs (VP8, else
 * VP9) and muxed by webm-muxer with the sound (Opus, the take's audio resampled to 48 kHz mono).
 */
export interface OfflineVideoOptions {
  /** Frames per second of the video (default 30). */
  fps?: number;
  duration: number;
  /** The canvas `render` draws into; its size is the video's (even sizes). */
  canvas: HTMLCanvasElement;
  /** Draws the picture at playhead t (s). */
  render(t: number, dt: number): void;
  audio: AudioBuffer | null;
  onProgress?: (fraction: number) => void;
}

export interface OfflineVideo {
  blob: Blob;
  frames: number;
  fps: number;
  codec: string;
  width: number;
  height: number;
}

/** True when this browser can render and encode offline (WebCodecs with VP8 or VP9 and Opus). */
export function offlineVideoSupported(): boolean {
  return typeof VideoEncoder !== 'undefined' && typeof AudioEncoder !== 'undefined';
}

// VP8 first: its software encoder is several times faster than VP9's, and every WebM player reads it.
const VIDEO_CODECS = [
  { config: 'vp8', webm: 'V_VP8' },
  { config: 'vp09.00.10.08', webm: 'V_VP9' },
];
const AUDIO_RATE = 48000;

async function pickVideoCodec(width: number, height: number, fps: number) {
  for (const c of VIDEO_CODECS) {
    const config: VideoEncoderConfig = { codec: c.config, width, height, bitrate: 2_500_000, framerate: fps };
    const support = await VideoEncoder.isConfigSupported(config);
    if (support.supported) return { ...c, config };
  }
  throw new Error('this browser cannot encode VP8 or VP9 video');
}

/** The take's sound as 48 kHz mono (Opus's rate), through an OfflineAudioContext. */
async function mono48k(audio: AudioBuffer, duration: number): Promise<Float32Array> {
  const ctx = new OfflineAudioContext(1, Math.max(1, Math.ceil(duration * AUDIO_RATE)), AUDIO_RATE);
  const src = ctx.createBufferSource();
  src.buffer = audio;
  src.connect(ctx.destination);
  src.start();
  return (await ctx.startRendering()).getChannelData(0);
}

export async function renderWebmOffline(o: OfflineVideoOptions): Promise<OfflineVideo> {
  const fps = o.fps ?? 30;
  const width = o.canvas.width & ~1;
  const height = o.canvas.height & ~1;
  const codec = await pickVideoCodec(width, height, fps);
  const target = new ArrayBufferTarget();
  const muxer = new Muxer({
    target,
    video: { codec: codec.webm, width, height, frameRate: fps },
    audio: o.audio ? { codec: 'A_OPUS', numberOfChannels: 1, sampleRate: AUDIO_RATE } : undefined,
  });
  let failure: Error | null = null;
  const fail = (e: DOMException) => {
    failure ??= new Error(`video encoding failed: ${e.message}`);
  };
  const video = new VideoEncoder({ output: (chunk, meta) => muxer.addVideoChunk(chunk, meta), error: fail });
  video.configure(codec.config);

  let audioEncoder: AudioEncoder | null = null;
  if (o.audio) {
    const samples = await mono48k(o.audio, o.duration);
    audioEncoder = new AudioEncoder({
      output: (chunk, meta) => muxer.addAudioChunk(chunk, meta),
      error: fail,
    });
    audioEncoder.configure({ codec: 'opus', sampleRate: AUDIO_RATE, numberOfChannels: 1, bitrate: 96_000 });
    // 20 ms packets, Opus's usual frame.
    const step = AUDIO_RATE / 50;
    for (let i = 0; i < samples.length; i += step) {
      const data = samples.subarray(i, Math.min(samples.length, i + step));
      const frame = new AudioData({
        format: 'f32-planar',
        sampleRate: AUDIO_RATE,
        numberOfFrames: data.length,
        numberOfChannels: 1,
        timestamp: Math.round((i / AUDIO_RATE) * 1e6),
        data: data.slice(),
      });
      audioEncoder.encode(frame);
      frame.close();
    }
  }

  const frames = Math.max(1, Math.round(o.duration * fps));
  for (let k = 0; k < frames; k++) {
    if (failure) throw failure;
    o.render(k / fps, 1 / fps);
    const frame = new VideoFrame(o.canvas, {
      timestamp: Math.round((k * 1e6) / fps),
      duration: Math.round(1e6 / fps),
      visibleRect: { x: 0, y: 0, width, height },
    });
    video.encode(frame, { keyFrame: k % (2 * fps) === 0 });
    frame.close();
    // Bounded queue, and a turn of the event loop so the page shows the progress.
    while (video.encodeQueueSize > 4) await new Promise((r) => setTimeout(r, 1));
    if (k % 5 === 0) {
      o.onProgress?.(k / frames);
      await new Promise((r) => setTimeout(r, 0));
    }
  }
  await video.flush();
  if (audioEncoder) await audioEncoder.flush();
  if (failure) throw failure;
  video.close();
  audioEncoder?.close();
  muxer.finalize();
  return {
    blob: new Blob([target.buffer], { type: 'video/webm' }),
    frames,
    fps,
    codec: codec.webm,
    width,
    height,
  };
}

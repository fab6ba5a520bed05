/**
 * Phones on line (streaming-features + streaming-decoder + streaming-phones) against the offline
 * transcription of the same sound, on a SIMULATED sample the demo ships (held-out subject s3).
 */
import { readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import { mixToMono } from '../../src/analysis/features.ts';
import { decodeWav } from '../../src/formats/wav.ts';
import { loadPhoneModelFile } from '../../src/transcription/node/load-model-file.ts';
import type { PhoneModel } from '../../src/transcription/phone-model.ts';
import { StreamingPhones, type StreamingPhoneFrame } from '../../src/transcription/streaming-phones.ts';
import { transcribeDetailed } from '../../src/transcription/transcribe.ts';

let model: PhoneModel;
const audio = decodeWav(new Uint8Array(readFileSync('public/static/samples/s3-ep043.wav')), 's3-ep043.wav');
let offline: string[];

beforeAll(async () => {
  model = await loadPhoneModelFile('models/phones.onnx');
  const d = await transcribeDetailed(audio, model);
  offline = new Array(d.nFrames).fill('sil');
  for (const s of d.segments)
    for (
      let k = Math.max(0, Math.round(s.start * 125 + 0.5));
      k < Math.min(d.nFrames, Math.round(s.end * 125 + 0.5));
      k++
    )
      offline[k] = s.label;
});

async function stream(block: number, options = {}): Promise<StreamingPhoneFrame[]> {
  const sp = new StreamingPhones(model, audio.sampleRate, options);
  const x = Float32Array.from(mixToMono(audio));
  const out: StreamingPhoneFrame[] = [];
  for (let i = 0; i < x.length; i += block) out.push(...(await sp.push(x.subarray(i, i + block))));
  out.push(...(await sp.flush()));
  return out;
}

describe('StreamingPhones', () => {
  it('decides every frame once, in order, close to the offline transcription', async () => {
    const frames = await stream(128);
    // The streaming analysis ends a frame or two earlier (no clipped windows past the last sample).
    expect(Math.abs(frames.length - offline.length)).toBeLessThanOrEqual(3);
    expect(frames.map((f) => f.index)).toEqual(frames.map((_, i) => i));
    const n = Math.min(frames.length, offline.length);
    let agree = 0;
    for (let k = 0; k < n; k++) agree += frames[k].label === offline[k] ? 1 : 0;
    const share = agree / n;
    console.log(`streaming (look-ahead 3, lag 2) vs offline frame agreement ${share.toFixed(3)}`);
    // Measured 0.96 on 6 held-out SIMULATED episodes (tmp eval); this one sample must not fall far below.
    expect(share).toBeGreaterThan(0.88);
    for (const f of frames)
      expect(f.label === 'sil' ? f.intensity === null : f.intensity !== null).toBe(true);
    expect(new Set(frames.map((f) => f.label)).size).toBeGreaterThan(3);
  });

  it('keeps every decided phone at least its minimum duration (one path of the HMM)', async () => {
    const frames = await stream(128);
    const { labels, segmentModel } = model.sidecar;
    let start = 0;
    for (let i = 1; i <= frames.length; i++) {
      if (i < frames.length && frames[i].label === frames[start].label) continue;
      const j = labels.indexOf(frames[start].label);
      // The last run may be cut by the end of the sound.
      if (i < frames.length) expect(i - start).toBeGreaterThanOrEqual(segmentModel.durations[j].minFrames);
      start = i;
    }
  });

  it('hardly depends on how the samples are split into blocks', async () => {
    const a = await stream(128);
    const b = await stream(4410);
    expect(b.length).toBe(a.length);
    // The streaming pitch's silence test uses the running peak of the samples pushed so far, so a
    // long block can change a voicing decision near it (one frame of this sample); nothing else differs.
    let same = 0;
    for (let k = 0; k < a.length; k++) same += a[k].label === b[k].label ? 1 : 0;
    expect(same / a.length).toBeGreaterThan(0.97);
    expect(b.map((f) => f.db)).toEqual(a.map((f) => f.db));
  });

  it('says how long after its sound a frame is decided', () => {
    const sp = new StreamingPhones(model, 48000, { lookahead: 3, lag: 2 });
    // 5 frames of look-ahead and lag, plus the Praat intensity window's half (32 ms).
    expect(sp.latencySeconds).toBeCloseTo(5 / 125 + 0.032, 3);
  });
});

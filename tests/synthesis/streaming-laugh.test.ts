/**
 * The streaming laugh end to end in Node, with a pulse: a frame comes out a bounded time after its
 * sound (latencySeconds plus at most a block), and the frame labelled with the pulse's time is the one
 * whose energy jumps (the frame index is the sound's time, not the time it was decided).
 */
import { readFileSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import { parseBundle } from '../../src/models/bundle.ts';
import { StreamingLaugh } from '../../src/synthesis/streaming-laugh.ts';
import { loadPhoneModelFile } from '../../src/transcription/node/load-model-file.ts';
import type { PhoneModel } from '../../src/transcription/phone-model.ts';

let model: PhoneModel;
const bundle = parseBundle(readFileSync('models/default.json', 'utf8'), 'models/default.json');
beforeAll(async () => {
  model = await loadPhoneModelFile('models/phones.onnx');
});

const FS = 48000;
const ONSET = 0.8;

/** Quiet noise, then a voiced "ha" burst train from ONSET (250 Hz harmonics, 4.5 bursts a second). */
function pulses(seconds: number): Float32Array {
  const rng = new Rng(3);
  const x = Float32Array.from({ length: Math.round(seconds * FS) }, () => rng.normal(0, 3e-4));
  for (let p = 0; p < 5; p++) {
    const a = Math.round((ONSET + p / 4.5) * FS);
    const n = Math.round(0.12 * FS);
    for (let i = 0; i < n; i++) {
      let s = 0;
      for (let h = 1; h <= 8; h++) s += Math.sin((2 * Math.PI * 250 * h * i) / FS) / h;
      x[a + i] += 0.25 * s * Math.min(1, i / (0.005 * FS));
    }
  }
  return x;
}

describe('StreamingLaugh', () => {
  it('puts a pulse on the frame of its time, and gives each frame a bounded time after its sound', async () => {
    const engine = new StreamingLaugh(bundle, model, FS, { seed: 1 });
    const x = pulses(2.2);
    const frames: { index: number; db: number; at: number; torso: number; jaw: number }[] = [];
    for (let i = 0; i < x.length; i += 128) {
      const block = x.subarray(i, i + 128);
      const pushed = i + block.length;
      for (const f of await engine.push(block))
        frames.push({ index: f.index, db: f.db, at: pushed, torso: f.angles[3], jaw: f.face[0] });
    }
    expect(frames.map((f) => f.index)).toEqual(frames.map((_, i) => i));
    // Every frame comes out once the samples up to its time + latencySeconds are in, within one block.
    const lat = engine.latencySeconds * FS;
    for (const f of frames) {
      const wait = f.at - Math.round((f.index / 125) * FS);
      expect(wait).toBeGreaterThanOrEqual(lat - 128);
      expect(wait).toBeLessThanOrEqual(lat + 128);
    }
    // The energy jumps at the pulse's frame (the 25 ms-class analysis windows smear it by a few frames).
    const jump = frames.findIndex((f) => f.db > frames[10].db + 20);
    console.log(
      `pulse at frame ${Math.round(ONSET * 125)}, energy up at frame ${jump}; latency ${(engine.latencySeconds * 1000).toFixed(0)} ms`,
    );
    expect(Math.abs(jump - ONSET * 125)).toBeLessThanOrEqual(4);
    // And the face answers it within the laugh (the jaw opens on the bursts), the body moves.
    const before = frames.filter((f) => f.index < ONSET * 125 - 5);
    const during = frames.filter((f) => f.index > ONSET * 125 && f.index < (ONSET + 1) * 125);
    expect(Math.max(...during.map((f) => f.jaw))).toBeGreaterThan(
      Math.max(...before.map((f) => f.jaw)) + 0.1,
    );
    const torso = during.map((f) => f.torso);
    expect(Math.max(...torso) - Math.min(...torso)).toBeGreaterThan(0.1);
  });

  it('without a bundle: the face only, the body at rest', async () => {
    const engine = new StreamingLaugh(null, model, FS, {});
    const x = pulses(1.4);
    let n = 0;
    for (let i = 0; i < x.length; i += 4800)
      for (const f of await engine.push(x.subarray(i, i + 4800))) {
        expect(Array.from(f.angles)).toEqual([0, 0, 0, 0, 0, 0]);
        n++;
      }
    expect(n).toBeGreaterThan(100);
  });
});

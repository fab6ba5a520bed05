import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import { logMelSpectrogram, melFilterbank } from '../../src/transcription/log-mel.ts';
import { useLogMelKernel } from '../../src/transcription/log-mel-kernel.ts';
import { referenceLogMel } from './log-mel-reference.ts';

const hzToMel = (f: number) => 2595 * Math.log10(1 + f / 700);
const melToHz = (m: number) => 700 * (10 ** (m / 2595) - 1);
/** Centre frequency of band b of the default 20-band 60-8000 Hz bank. */
const centre = (b: number) => melToHz(hzToMel(60) + ((hzToMel(8000) - hzToMel(60)) * (b + 1)) / 21);

describe('log-mel front end', () => {
  it('a sine at a band centre reads its mean square (A^2 / 2) in that band, at any sample rate', () => {
    const A = 0.1;
    const expected = 10 * Math.log10((A * A) / 2 / 4e-10);
    for (const fs of [16000, 44100, 48000, 96000]) {
      for (const b of [8, 14, 18]) {
        const f = centre(b);
        const x = Float32Array.from(
          { length: Math.round(0.5 * fs) },
          (_, i) => A * Math.sin((2 * Math.PI * f * i) / fs),
        );
        const { data, nMel, nFrames } = logMelSpectrogram(x, fs);
        expect(nFrames).toBe(Math.round(0.5 * 125));
        const k = 30; // a frame well inside the signal
        expect(Math.abs(data[k * nMel + b] - expected)).toBeLessThan(1);
        // Bands far from the tone are much lower.
        expect(data[k * nMel + (b > 10 ? 2 : 19)]).toBeLessThan(expected - 30);
      }
    }
  });

  it('digital silence sits at the 0 dB floor; bands above Nyquist stay there at 8 kHz', () => {
    const { data } = logMelSpectrogram(new Float32Array(8000), 16000);
    expect(data.every((v) => v === 0)).toBe(true);
    const rng = (i: number) => Math.sin(i * 12.9898) * 43758.5453;
    const noise = Float32Array.from(
      { length: 8000 },
      (_, i) => 0.2 * ((rng(i) - Math.floor(rng(i))) * 2 - 1),
    );
    const low = logMelSpectrogram(noise, 8000);
    const bank = melFilterbank(256, 8000, 20, 60, 8000);
    const lastBand = bank.findIndex((b) => b.weights.every((w) => w === 0));
    expect(lastBand).toBeGreaterThan(10);
    expect(low.data[20 * 20 + 19]).toBe(0);
    expect(low.data[20 * 20 + 5]).toBeGreaterThan(40);
  });
});

describe('log-mel fast paths', () => {
  const noise = (n: number, seed: number) => {
    const rng = new Rng(seed);
    return Float32Array.from({ length: n }, (_, i) => 0.3 * (rng.next() * 2 - 1) + 0.2 * Math.sin(i * 0.05));
  };

  it('the WebAssembly kernel and the JS loop give the first implementation bit for bit', () => {
    for (const fs of [8000, 16000, 22050, 44100, 48000, 96000]) {
      // Lengths with an odd number of frames and with edge frames reaching past both ends.
      for (const seconds of [0.013, 0.37, 2.1]) {
        const x = noise(Math.round(seconds * fs), fs + seconds);
        const ref = referenceLogMel(x, fs, { floorDb: -30 });
        useLogMelKernel(true);
        const wasm = logMelSpectrogram(x, fs, { floorDb: -30 });
        useLogMelKernel(false);
        const js = logMelSpectrogram(x, fs, { floorDb: -30 });
        useLogMelKernel(true);
        expect(wasm.nFrames).toBe(ref.nFrames);
        expect(Buffer.from(wasm.data.buffer).equals(Buffer.from(ref.data.buffer))).toBe(true);
        expect(Buffer.from(js.data.buffer).equals(Buffer.from(ref.data.buffer))).toBe(true);
      }
    }
    const x64 = Float64Array.from(noise(30000, 7), (v) => v * 1.000001);
    const a = logMelSpectrogram(x64, 44100);
    expect(Buffer.from(a.data.buffer).equals(Buffer.from(referenceLogMel(x64, 44100).data.buffer))).toBe(
      true,
    );
  });
});

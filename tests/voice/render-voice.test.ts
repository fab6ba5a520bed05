import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import { generateEpisode, planOf } from '../../src/corpus/simulator/generate.ts';
import { defaultParams } from '../../src/corpus/simulator/params.ts';
import { buildDrive } from '../../src/corpus/simulator/respiration.ts';
import { simulatorVoice, synthesizeVoice } from '../../src/corpus/simulator/voice-synth.ts';
import { realFft } from '../../src/analysis/fft.ts';
import { DEFAULT_VOICE, renderVoice, withVoice } from '../../src/voice/index.ts';
import { medianPitch, rms, SCORE } from './scores.ts';

describe('renderVoice', () => {
  it('is deterministic for a seed and follows the score (pitch, levels)', () => {
    const a = renderVoice(SCORE, DEFAULT_VOICE, new Rng(3));
    const b = renderVoice(SCORE, DEFAULT_VOICE, new Rng(3));
    const c = renderVoice(SCORE, DEFAULT_VOICE, new Rng(4));
    expect(a.samples.length).toBe(Math.round(1.2 * 44100));
    expect(Buffer.from(a.samples.buffer).equals(Buffer.from(b.samples.buffer))).toBe(true);
    expect(Buffer.from(a.samples.buffer).equals(Buffer.from(c.samples.buffer))).toBe(false);
    const fs = a.sampleRate;
    const vowel = rms(a.samples, 0.35 * fs, 0.55 * fs);
    const h = rms(a.samples, 0.22 * fs, 0.28 * fs);
    const sil = rms(a.samples, 0.05 * fs, 0.15 * fs);
    expect(vowel).toBeGreaterThan(3 * h);
    expect(h).toBeGreaterThan(10 * sil);
    expect(medianPitch(a.samples, fs, 0.35, 0.55)).toBeGreaterThan(220 * 0.97);
    expect(medianPitch(a.samples, fs, 0.35, 0.55)).toBeLessThan(220 * 1.03);
    // The 125 fps F0 it reports is the F0 it generated.
    expect(a.f0Frames[Math.round(0.45 * 125)]).toBeCloseTo(220, 6);
    expect(a.f0Frames[Math.round(0.1 * 125)]).toBe(0);
  });

  it('renders a score with gaps between phones to finite samples', () => {
    const gappy = { ...SCORE, phones: SCORE.phones.filter((_, i) => i !== 3) };
    const r = renderVoice(gappy, DEFAULT_VOICE, new Rng(1));
    expect(r.samples.every(Number.isFinite)).toBe(true);
  });

  it('takes a pitch contour over the phones own F0', () => {
    const hz = new Float64Array(Math.round(1.2 * 125) + 1).fill(330);
    const r = renderVoice({ ...SCORE, pitch: { fps: 125, hz } }, DEFAULT_VOICE, new Rng(1));
    const m = medianPitch(r.samples, r.sampleRate, 0.35, 0.55);
    expect(Math.abs(m / 330 - 1)).toBeLessThan(0.03);
  });

  it('moves the formants with the tract length and band-limits at 16 kHz', () => {
    const centroid = (x: Float32Array, fs: number) => {
      const n = 4096;
      const seg = x.subarray(Math.round(0.36 * fs), Math.round(0.36 * fs) + n);
      const re = new Float64Array(n / 2 + 1);
      const im = new Float64Array(n / 2 + 1);
      realFft(n).forward(
        Float64Array.from(seg, (v, i) => v * (0.5 - 0.5 * Math.cos((2 * Math.PI * i) / n))),
        re,
        im,
      );
      let num = 0;
      let den = 0;
      for (let k = 1; k < n / 2; k++) {
        const p = re[k] ** 2 + im[k] ** 2;
        num += ((k * fs) / n) * p;
        den += p;
      }
      return num / den;
    };
    const long = renderVoice(SCORE, withVoice(DEFAULT_VOICE, { tract: { formantScale: 0.85 } }), new Rng(2));
    const short = renderVoice(SCORE, withVoice(DEFAULT_VOICE, { tract: { formantScale: 1.25 } }), new Rng(2));
    expect(centroid(short.samples, 44100)).toBeGreaterThan(1.1 * centroid(long.samples, 44100));
    const phone = renderVoice(
      SCORE,
      withVoice(DEFAULT_VOICE, { recording: { sampleRate: 16000, highPassHz: 300, lowPassHz: 3400 } }),
      new Rng(2),
    );
    expect(phone.sampleRate).toBe(16000);
    expect(phone.samples.length).toBe(Math.round(1.2 * 16000));
    expect(phone.samples.every(Number.isFinite)).toBe(true);
    expect(centroid(phone.samples, 16000)).toBeLessThan(3400);
  });

  it('is the simulated corpus voice (the simulator renders through it)', () => {
    const params = defaultParams(1);
    const sim = generateEpisode(params, 's2', 0);
    const plan = planOf(params, 's2', 0);
    const subject = params.subjects.find((s) => s.id === 's2')!;
    const rng = new Rng(params.seed).fork('subject:s2').fork('episode:0').fork('voice');
    const again = renderVoice(
      { duration: plan.duration, phones: plan.phones, drive: buildDrive(plan, params.respiration) },
      simulatorVoice(subject.voice, params.synth),
      rng,
    );
    expect(Buffer.from(again.samples.buffer).equals(Buffer.from(sim.episode.audio.channels[0].buffer))).toBe(
      true,
    );
    expect(synthesizeVoice).toBeTypeOf('function');
  });
});

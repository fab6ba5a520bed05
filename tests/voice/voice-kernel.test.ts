/**
 * The voice's WebAssembly kernel (src/voice/wasm/assembly/voice.ts) gives its JS loops' bits: the
 * sample loop of renderVoice (voicing, h, nareal friction, bursts, inhalations, a pending normal in the
 * Rng, the Rng's state after) and the calibration passes of renderLaughAudio (Praat intensity, gain).
 */
import { afterEach, describe, expect, it } from 'vitest';
import { IntensityWindow, praatIntensity } from '../../src/analysis/praat-intensity.ts';
import { log10 } from '../../src/core/portable-math.ts';
import { Rng } from '../../src/core/prng.ts';
import type { LaughPlan } from '../../src/planner/plan-laugh.ts';
import { extractFeatures } from '../../src/analysis/features.ts';
import { renderLaughAudio } from '../../src/planner/render-laugh-audio.ts';
import { DEFAULT_VOICE, renderVoice, type VoiceScore, withVoice } from '../../src/voice/index.ts';
import { kernelCalibrate, useVoiceKernel } from '../../src/voice/voice-kernel.ts';

/** Every sound class the sample loop renders, with a pitch contour over part of it. */
const SCORE: VoiceScore = {
  duration: 1.6,
  phones: [
    { label: 'sil', start: 0, end: 0.1, loudness: 0, airflow: 'none', f0: [0, 0, 0] },
    { label: 'fricative', start: 0.1, end: 0.2, loudness: 0.7, airflow: 'exhale', f0: [0, 0, 0] },
    { label: 'a', start: 0.2, end: 0.45, loudness: 0.8, airflow: 'exhale', f0: [220, 260, 240] },
    { label: 'click', start: 0.45, end: 0.5, loudness: 0.5, airflow: 'none', f0: [0, 0, 0] },
    { label: 'ne', start: 0.5, end: 0.65, loudness: 0.6, airflow: 'exhale', f0: [0, 0, 0] },
    { label: 'e', start: 0.65, end: 0.9, loudness: 0.6, airflow: 'exhale', f0: [200, 245, 300] },
    { label: 'nasal', start: 0.9, end: 1.0, loudness: 0.5, airflow: 'exhale', f0: [250, 240, 230] },
    { label: 'plosive', start: 1.0, end: 1.1, loudness: 0.6, airflow: 'exhale', f0: [0, 0, 0] },
    { label: 'fricative', start: 1.1, end: 1.35, loudness: 0.5, airflow: 'inhale', f0: [0, 0, 0] },
    { label: 'ne', start: 1.35, end: 1.5, loudness: 0.4, airflow: 'inhale', f0: [0, 0, 0] },
    { label: 'sil', start: 1.5, end: 1.6, loudness: 0, airflow: 'none', f0: [0, 0, 0] },
  ],
  pitch: { fps: 125, hz: Float64Array.from({ length: 201 }, (_, k) => (k > 30 && k < 60 ? 300 + k : 0)) },
};

const same = (a: ArrayLike<number>, b: ArrayLike<number>) =>
  a.length === b.length &&
  Buffer.from(Float64Array.from(a).buffer).equals(Buffer.from(Float64Array.from(b).buffer));

afterEach(() => useVoiceKernel(true));

describe('the voice kernel', () => {
  it('renders the JS loop bit for bit and leaves the Rng where the JS loop does', () => {
    const voices = [
      DEFAULT_VOICE,
      withVoice(DEFAULT_VOICE, {
        recording: { sampleRate: 16000, highPassHz: 60, lowPassHz: 7000, outputGain: 3 },
        source: { jitter: 0.05, shimmer: 0.2, breathiness: 0.2 },
        tract: { formantScale: 1.2 },
      }),
    ];
    for (const voice of voices)
      for (const pending of [false, true]) {
        const run = (kernel: boolean) => {
          useVoiceKernel(kernel);
          const rng = new Rng(5);
          if (pending) rng.normal();
          const out = renderVoice(SCORE, voice, rng);
          return { out, after: [rng.normal(), rng.normal(), rng.next()] };
        };
        const js = run(false);
        const wasm = run(true);
        expect(same(js.out.samples, wasm.out.samples), `${voice.recording.sampleRate} Hz`).toBe(true);
        expect(same(js.out.f0Frames, wasm.out.f0Frames)).toBe(true);
        expect(wasm.after).toEqual(js.after);
        // Not trivially equal: the voiced part sounds.
        expect(Math.max(...wasm.out.samples.subarray(0, 16000).map(Math.abs))).toBeGreaterThan(0.01);
      }
  });

  it("measures praatIntensity's frames and calibrates a planned laugh as the JS passes do", () => {
    // A plan whose contours are a rendering's own analysis (no planner needed).
    const heard = renderVoice(SCORE, DEFAULT_VOICE, new Rng(9));
    const features = extractFeatures(
      { sampleRate: heard.sampleRate, channels: [heard.samples] },
      { fps: 125 },
    );
    const plan: LaughPlan = {
      duration: SCORE.duration,
      phones: SCORE.phones.map((p, i) => ({
        label: p.label,
        start: p.start,
        end: p.end,
        intensity: 'high',
        state: 0,
        bout: i,
      })),
      features,
      intensity: new Float64Array(features.energyDb.length).fill(0.5),
      seed: 3,
    };
    useVoiceKernel(false);
    const js = renderLaughAudio(plan).audio.channels[0];
    useVoiceKernel(true);
    const wasm = renderLaughAudio(plan).audio.channels[0];
    expect(same(js, wasm)).toBe(true);
    // The kernel's mean squares are praatIntensity's (no mean subtraction) before the logarithm.
    const raw = renderLaughAudio(plan, { calibrationPasses: 0 }).audio.channels[0];
    const fs = 44100;
    const ref = praatIntensity(Float64Array.from(raw), fs, { timeStep: 1 / 125, subtractMean: false });
    let seen: Float64Array | null = null;
    const nFrames = ref.nFrames;
    const dx = 1 / fs;
    const centres = Int32Array.from(
      { length: nFrames },
      (_, k) => Math.round((ref.t1 + k * ref.dt - 0.5 * dx) / dx + 1) - 1,
    );
    expect(
      kernelCalibrate(raw.slice(), {
        fs,
        window: new IntensityWindow(fs, { timeStep: 1 / 125, subtractMean: false }),
        centres,
        nGain: 3,
        fps: 125,
        passes: 1,
        gainOf: (ms) => {
          seen = ms.slice();
          return new Float64Array(3).fill(1);
        },
      }),
    ).toBe(true);
    const db = Array.from(seen as unknown as Float64Array, (m) => (m < 1e-30 ? -300 : 10 * log10(m)));
    expect(same(db, ref.db)).toBe(true);
  });
});

import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import {
  BASE_DIM,
  baseFeatures,
  INPUT_DIM,
  N_MEL,
  stackAll,
} from '../../src/transcription/frame-features.ts';
import {
  fitIntensityModel,
  INTENSITY_FEATURES,
  type IntensitySample,
  intensityContext,
  LEVEL_INVARIANT_INTENSITY_FEATURES,
  predictIntensity,
  segmentIntensityFeatures,
} from '../../src/transcription/intensity.ts';
import { augmentAudio, butterworth } from '../../src/transcription/augment-audio.ts';
import { gateSilence, SILENCE_GATE_REL_DB } from '../../src/transcription/transcribe.ts';
import { accuracy, inverseSqrtFrequencyWeights, trainMlp } from '../../src/transcription/mlp-train.ts';

/** Three 2-D Gaussian blobs, class 2 rare. */
function blobs(rng: Rng, n: number, rareShare: number) {
  const centres = [
    [-2, 0],
    [2, 0],
    [0, 2.2],
  ];
  const x = new Float32Array(n * 2);
  const y = new Uint8Array(n);
  for (let i = 0; i < n; i++) {
    const c = rng.next() < rareShare ? 2 : rng.int(2);
    y[i] = c;
    x[2 * i] = centres[c][0] + rng.normal(0, 0.8);
    x[2 * i + 1] = centres[c][1] + rng.normal(0, 0.8);
  }
  return { x, y, n, dim: 2 };
}

describe('MLP trainer (AdamW, weighted softmax cross-entropy)', () => {
  it('learns separable blobs, and class weights raise the rare class recall', () => {
    const rng = new Rng(2);
    const train = blobs(rng, 2000, 0.04);
    const test = blobs(rng, 3000, 0.3);
    const opts = {
      hidden: [16],
      nClasses: 3,
      epochs: 8,
      batchSize: 64,
      learningRate: 3e-3,
      weightDecay: 1e-4,
    };
    const weighted = trainMlp(train, opts, new Rng(1));
    const flat = trainMlp(train, { ...opts, classWeights: new Float64Array([1, 1, 1]) }, new Rng(1));
    expect(accuracy(weighted.mlp, test)).toBeGreaterThan(0.85);
    const rareOnly = (() => {
      const idx = Array.from(test.y.keys()).filter((i) => test.y[i] === 2);
      const x = new Float32Array(idx.length * 2);
      idx.forEach((i, k) => {
        x.set(test.x.subarray(2 * i, 2 * i + 2), 2 * k);
      });
      return { x, y: new Uint8Array(idx.length).fill(2), n: idx.length, dim: 2 };
    })();
    expect(accuracy(weighted.mlp, rareOnly)).toBeGreaterThan(accuracy(flat.mlp, rareOnly) + 0.03);
    expect(weighted.finalLoss).toBeLessThan(0.5);
  });

  it('inverse square-root frequency weights: mean 1 over present classes, 0 for absent ones', () => {
    const w = inverseSqrtFrequencyWeights([0, 0, 0, 0, 1, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3, 3], 5);
    expect(w[2]).toBe(0);
    expect(w[4]).toBe(0);
    expect((w[0] + w[1] + w[3]) / 3).toBeCloseTo(1, 12);
    expect(w[1] / w[0]).toBeCloseTo(Math.sqrt(4 / 1), 12);
  });
});

describe('intensity model', () => {
  it('learns a threshold per phone on a shared loudness score', () => {
    const rng = new Rng(4);
    const samples: IntensitySample[] = [];
    // Phone 5 is high above 70 dB, phone 11 above 60 dB; the other features are noise.
    for (let i = 0; i < 800; i++) {
      const label = i % 2 ? 5 : 11;
      const db = rng.uniform(40, 90);
      const x = [db / 10, rng.normal(), rng.normal(), rng.normal(), rng.normal(), rng.next(), rng.normal()];
      samples.push({ x, label, high: db > (label === 5 ? 70 : 60) });
    }
    // The first 7 features (energyAbs ... logDuration); x holds exactly those.
    const m = fitIntensityModel(samples, 12, INTENSITY_FEATURES.slice(0, 7));
    const at = (db: number, label: number) => predictIntensity(m, [db / 10, 0, 0, 0, 0, 0.5, 0], label);
    expect(at(66, 5)).toBe('low');
    expect(at(74, 5)).toBe('high');
    expect(at(56, 11)).toBe('low');
    expect(at(64, 11)).toBe('high');
  });
});

describe('frame features', () => {
  it('have the documented sizes and are gain-invariant (levels relative to the recording reference)', () => {
    const fs = 16000;
    const rng = new Rng(6);
    const x = new Float32Array(fs);
    for (let i = 0; i < fs; i++) {
      const t = i / fs;
      const env = Math.max(0, Math.sin(2 * Math.PI * 4.5 * t));
      x[i] =
        env * (0.3 * Math.sin(2 * Math.PI * 250 * t) + 0.1 * Math.sin(2 * Math.PI * 500 * t)) +
        rng.normal(0, 0.003);
    }
    const a = baseFeatures({ sampleRate: fs, channels: [x] });
    const b = baseFeatures({ sampleRate: fs, channels: [x.map((v) => v * 0.25)] });
    expect(a.nFrames).toBe(125);
    expect(a.data.length).toBe(125 * BASE_DIM);
    expect(stackAll(a).length).toBe(125 * INPUT_DIM);
    expect(b.referenceDb).toBeCloseTo(a.referenceDb - 20 * Math.log10(4), 1);
    let maxDiff = 0;
    for (let i = 0; i < a.data.length; i++) maxDiff = Math.max(maxDiff, Math.abs(a.data[i] - b.data[i]));
    expect(maxDiff).toBeLessThan(0.05);
  });

  it('silence stays quiet: the reference level never drops below 35 dB', () => {
    const f = baseFeatures({ sampleRate: 16000, channels: [new Float32Array(8000)] });
    expect(f.referenceDb).toBe(35);
    expect(f.rawReferenceDb).toBeLessThan(-100);
    for (let k = 0; k < f.nFrames; k++) expect(f.data[k * BASE_DIM]).toBeLessThanOrEqual(-35);
  });

  it('mel mean normalisation removes most of a fixed channel colouring (a 400 Hz high-pass)', () => {
    const fs = 16000;
    const x = pulses(fs, 7);
    const y = butterworth(x, fs, 400, 'highpass', 2);
    const diff = (cmn: boolean) => {
      const a = baseFeatures({ sampleRate: fs, channels: [x] }, undefined, { melMeanNormalisation: cmn });
      const b = baseFeatures({ sampleRate: fs, channels: [y] }, undefined, { melMeanNormalisation: cmn });
      let s = 0;
      let n = 0;
      for (let k = 0; k < a.nFrames; k++) {
        if (!(a.acoustic.energyDb[k] > a.referenceDb - 20)) continue;
        for (let j = 0; j < N_MEL; j++) s += Math.abs(a.data[k * BASE_DIM + j] - b.data[k * BASE_DIM + j]);
        n += N_MEL;
      }
      return s / n;
    };
    const raw = diff(false);
    const cmn = diff(true);
    expect(raw).toBeGreaterThan(3);
    expect(cmn).toBeLessThan(0.5 * raw);
  });

  it('the silence gate is relative to the recording: the same frames are gated at +-20 dB', () => {
    const fs = 16000;
    const x = pulses(fs, 8);
    const gated = (db: number) => {
      const f = baseFeatures({ sampleRate: fs, channels: [x.map((v) => v * 10 ** (db / 20))] });
      const K = 3;
      const post = new Float32Array(f.nFrames * K).fill(1 / K);
      gateSilence(post, f, 0, K);
      return Array.from({ length: f.nFrames }, (_, t) => post[t * K] > 0.9);
    };
    const g0 = gated(0);
    // Some frames are gated (the pauses' noise is ~50 dB below the pulses), not all.
    expect(g0.filter(Boolean).length).toBeGreaterThan(10);
    expect(g0.filter((v) => !v).length).toBeGreaterThan(10);
    for (const db of [-20, 20]) {
      const g = gated(db);
      const changed = g.filter((v, t) => v !== g0[t]).length;
      expect(changed).toBeLessThanOrEqual(2);
    }
    expect(SILENCE_GATE_REL_DB).toBe(45);
  });
});

describe('level-invariant intensity features', () => {
  it('do not move when the recording gain changes (energyAbs does)', () => {
    const fs = 16000;
    const x = pulses(fs, 9);
    const feats = (db: number) => {
      const f = baseFeatures({ sampleRate: fs, channels: [x.map((v) => v * 10 ** (db / 20))] });
      return segmentIntensityFeatures(intensityContext(f.acoustic, f.referenceDb), 30, 60);
    };
    const a = feats(0);
    const b = feats(-15);
    for (const name of LEVEL_INVARIANT_INTENSITY_FEATURES) {
      const i = INTENSITY_FEATURES.indexOf(name);
      expect(Math.abs(a[i] - b[i])).toBeLessThan(0.02);
    }
    expect(
      a[INTENSITY_FEATURES.indexOf('energyAbs')] - b[INTENSITY_FEATURES.indexOf('energyAbs')],
    ).toBeCloseTo(1.5, 1);
  });

  it('an augmented copy keeps about the duration of the episode', () => {
    const x = pulses(44100, 10);
    const a = augmentAudio({ sampleRate: 44100, channels: [x] }, new Rng(3));
    expect(a.audio.channels[0].length / a.audio.sampleRate).toBeCloseTo(1, 2);
  });
});

/** 1 s of voiced pulses at 4.5 Hz (250 Hz harmonics) over faint noise 50 dB down. */
function pulses(fs: number, seed: number): Float32Array {
  const rng = new Rng(seed);
  const x = new Float32Array(fs);
  for (let i = 0; i < fs; i++) {
    const t = i / fs;
    const env = Math.max(0, Math.sin(2 * Math.PI * 4.5 * t)) ** 2;
    let v = 0;
    for (let h = 1; h <= 12; h++) v += Math.sin(2 * Math.PI * 250 * h * t) / h;
    x[i] = 0.3 * env * v + rng.normal(0, 0.3 * 10 ** (-50 / 20));
  }
  return x;
}

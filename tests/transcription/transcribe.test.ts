/**
 * The shipped model (models/phones.onnx + models/phones.json) on bad and odd input: it must
 * never crash or hang, give silence for silence, cover the whole recording, and reject unusable
 * input with a FormatError.
 */
import { readFileSync, statSync } from 'node:fs';
import { beforeAll, describe, expect, it } from 'vitest';
import { FormatError } from '../../src/core/errors.ts';
import { Rng } from '../../src/core/prng.ts';
import type { AudioData, PhoneSegment } from '../../src/core/types.ts';
import { readLaughTextGrid } from '../../src/formats/laugh-textgrid.ts';
import { decodeWav } from '../../src/formats/wav.ts';
import { laughStatistics } from '../../src/transcription/laugh-statistics.ts';
import { loadPhoneModelFile } from '../../src/transcription/node/load-model-file.ts';
import { loadPhoneModel, type PhoneModel } from '../../src/transcription/phone-model.ts';
import { transcribe, transcribeToTextGrid } from '../../src/transcription/transcribe.ts';

let model: PhoneModel;
beforeAll(async () => {
  model = await loadPhoneModelFile('models/phones.onnx');
});

const mono = (x: Float32Array, sampleRate = 44100): AudioData => ({ sampleRate, channels: [x] });

function noise(n: number, amp: number, seed: number): Float32Array {
  const rng = new Rng(seed);
  return Float32Array.from({ length: n }, () => rng.normal(0, amp));
}

/** A crude laugh: 5 voiced bursts (300 Hz harmonics) at 4.5 Hz preceded by noise bursts. */
function crudeLaugh(fs: number): Float32Array {
  const x = noise(Math.round(fs * 2), 0.0005, 4);
  const rng = new Rng(5);
  for (let p = 0; p < 5; p++) {
    const t0 = 0.4 + p / 4.5;
    for (let i = 0; i < Math.round(0.05 * fs); i++) x[Math.round(t0 * fs) + i] += rng.normal(0, 0.05);
    const v0 = Math.round((t0 + 0.05) * fs);
    for (let i = 0; i < Math.round(0.08 * fs); i++) {
      const t = i / fs;
      let s = 0;
      for (let h = 1; h <= 10; h++) s += Math.sin(2 * Math.PI * 300 * h * t) / h;
      x[v0 + i] += 0.2 * s * Math.sin((Math.PI * i) / (0.08 * fs));
    }
  }
  return x;
}

/** Segments tile [0, duration] without gaps or overlaps, with valid fields. */
function expectTiling(segs: PhoneSegment[], duration: number): void {
  expect(segs.length).toBeGreaterThan(0);
  expect(segs[0].start).toBe(0);
  expect(segs[segs.length - 1].end).toBeCloseTo(duration, 9);
  for (let i = 0; i < segs.length; i++) {
    const s = segs[i];
    expect(s.end).toBeGreaterThan(s.start);
    if (i > 0) expect(s.start).toBeCloseTo(segs[i - 1].end, 12);
    expect(s.label === 'sil' ? s.intensity === null : s.intensity === 'low' || s.intensity === 'high').toBe(
      true,
    );
  }
}

describe('shipped transcription model', () => {
  it('is small and its sidecar records the held-out metrics', () => {
    expect(statSync('models/phones.onnx').size).toBeLessThan(1024 * 1024);
    const side = JSON.parse(readFileSync('models/phones.json', 'utf8'));
    expect(side.metrics.heldOut.subjects).toEqual(['s3']);
    expect(side.training.trainSubjects).toEqual([
      's1',
      's2',
      'men',
      'women',
      'children',
      'breathy',
      'men-sms',
      'women-sms',
      'children-sms',
      'breathy-sms',
    ]);
    // The held-out family in both synthesizers.
    expect(side.metrics.heldOutVoices.map((v: { subjects: string[] }) => v.subjects)).toEqual([
      ['hoarse'],
      ['hoarse-sms'],
    ]);
  });

  it('digital silence gives one silence segment over the whole recording', async () => {
    const segs = await transcribe(mono(new Float32Array(44100 * 2)), model);
    expect(segs).toEqual([{ label: 'sil', intensity: null, start: 0, end: 2 }]);
  });

  it('very quiet background noise is silence', async () => {
    const segs = await transcribe(mono(noise(44100, 1e-4, 1)), model);
    expect(segs.map((s) => s.label)).toEqual(['sil']);
  });

  it('very short audio (0, 1 sample, 30 ms) gives a usable result', async () => {
    expect(await transcribe(mono(new Float32Array(0)), model)).toEqual([]);
    const one = await transcribe(mono(new Float32Array([0.5])), model);
    expect(one.length).toBeLessThanOrEqual(1);
    const short = await transcribe(mono(noise(Math.round(0.03 * 44100), 0.1, 2)), model);
    expectTiling(short, Math.round(0.03 * 44100) / 44100);
  });

  it('loud white noise, DC offset, clipping, stereo, 8 kHz and 192 kHz: no crash, whole recording covered', async () => {
    const fs = 44100;
    const cases: [string, AudioData][] = [
      ['white noise', mono(noise(fs * 2, 0.3, 3))],
      ['dc offset', mono(crudeLaugh(fs).map((v) => v + 0.4))],
      ['clipped', mono(crudeLaugh(fs).map((v) => Math.max(-0.05, Math.min(0.05, v * 20))))],
      ['stereo', { sampleRate: fs, channels: [crudeLaugh(fs), crudeLaugh(fs).map((v) => v * 0.5)] }],
      ['8 kHz', mono(crudeLaugh(8000), 8000)],
      ['192 kHz', mono(crudeLaugh(192000), 192000)],
    ];
    for (const [, audio] of cases) {
      const segs = await transcribe(audio, model);
      expectTiling(segs, audio.channels[0].length / audio.sampleRate);
    }
  });

  it('on a real laugh (justforlaughs wav, no labels) it finds laugh syllables at a plausible rate', async () => {
    const f = '../shared/real-laughs/korymath_justforlaughs__example_audio.wav';
    const audio = decodeWav(new Uint8Array(readFileSync(f)), f);
    const segs = await transcribe(audio, model);
    expectTiling(segs, audio.channels[0].length / audio.sampleRate);
    const st = laughStatistics([segs]);
    // laughter-facts.md: pulse rates 4.3-5.6 Hz measured on these recordings, 3.6-5 Hz in AVLC.
    expect(st.syllableIntervals.length).toBeGreaterThanOrEqual(5);
    expect(st.syllableRateHz).toBeGreaterThan(3.3);
    expect(st.syllableRateHz).toBeLessThan(6.5);
    // The manifest's detector puts the laugh at 2.645-5.262 s: there is phone content there.
    let inside = 0;
    for (const x of segs) {
      if (x.label !== 'sil') inside += Math.max(0, Math.min(x.end, 5.262) - Math.max(x.start, 2.645));
    }
    expect(inside).toBeGreaterThan(0.5);
    // The first 0.95 s is room noise (energy 1-26 dB against 60-80 dB in the voice): silence.
    const lead = segs.filter((x) => x.start < 0.95);
    expect(lead.map((x) => x.label)).toEqual(['sil']);
    expect(lead[0].end).toBeGreaterThan(0.9);
  });

  it('a crude synthetic laugh is not all silence', async () => {
    const segs = await transcribe(mono(crudeLaugh(44100)), model);
    expect(segs.filter((s) => s.label !== 'sil').length).toBeGreaterThan(2);
  });

  it('writes a TextGrid that reads back to the same transcription', async () => {
    const audio = mono(crudeLaugh(44100));
    const segs = await transcribe(audio, model);
    const tg = await transcribeToTextGrid(audio, model);
    const back = readLaughTextGrid(tg, 'auto.TextGrid').phones;
    expect(back.length).toBe(segs.length);
    back.forEach((b, i) => {
      expect(b.label).toBe(segs[i].label);
      expect(b.intensity).toBe(segs[i].intensity);
      expect(b.start).toBeCloseTo(segs[i].start, 9);
      expect(b.end).toBeCloseTo(segs[i].end, 9);
    });
  });

  it('unusable input is a FormatError naming the place', async () => {
    await expect(transcribe({ sampleRate: 44100, channels: [] }, model)).rejects.toThrow(FormatError);
    await expect(
      transcribe(mono(new Float32Array([0, Number.NaN, 0])), model, { name: 'x.wav' }),
    ).rejects.toThrow(/x\.wav: channel 0, sample 1/);
    await expect(transcribe(mono(new Float32Array(10), Number.NaN), model)).rejects.toThrow(/sampleRate/);
    await expect(transcribe(mono(new Float32Array(4000), 4000), model, { name: 'low.wav' })).rejects.toThrow(
      /low\.wav: sampleRate: expected a sampling rate from 8000 to 192000 Hz, found 4000/,
    );
    const json = readFileSync('models/phones.json', 'utf8');
    await expect(loadPhoneModel(new Uint8Array([1, 2, 3, 4]), json)).rejects.toThrow(FormatError);
    await expect(
      loadPhoneModel(readFileSync('models/phones.onnx'), '{"format": "x"}', { sidecarName: 'm.json' }),
    ).rejects.toThrow(/m\.json: \$\.format/);
    await expect(
      loadPhoneModel(readFileSync('models/phones.onnx'), '{ not json', { sidecarName: 'm.json' }),
    ).rejects.toThrow(/m\.json: JSON text/);
    const side = JSON.parse(json);
    side.featureSd[3] = -1;
    await expect(
      loadPhoneModel(readFileSync('models/phones.onnx'), side, { sidecarName: 'm.json' }),
    ).rejects.toThrow(/\$\.featureSd\.3/);
  });
});

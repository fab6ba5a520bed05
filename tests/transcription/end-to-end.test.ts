/**
 * End to end on a tiny simulated corpus (generated in memory): train on s1 + s2, transcribe
 * held-out s3 through the shipped path (ONNX in onnxruntime-web + Viterbi + intensity) and
 * compare with the majority-class baseline. Audio at 16 kHz to keep the test fast.
 */
import { beforeAll, describe, expect, it } from 'vitest';
import { generateEpisode } from '../../src/corpus/simulator/generate.ts';
import { defaultParams, mergeParams } from '../../src/corpus/simulator/params.ts';
import type { Episode } from '../../src/core/types.ts';
import { poolScores, type TranscriptionScore } from '../../src/transcription/evaluate-transcription.ts';
import { mlpToOnnx } from '../../src/transcription/onnx-export.ts';
import {
  loadPhoneModel,
  type PhoneModel,
  parseSidecar,
  serializeSidecar,
} from '../../src/transcription/phone-model.ts';
import { prepareEpisode, trainPhoneModel } from '../../src/transcription/train-phone-model.ts';
import { transcribe } from '../../src/transcription/transcribe.ts';

const params = mergeParams(defaultParams(5), { synth: { sampleRate: 16000 } });
const episodes = (subject: string, n: number): Episode[] =>
  Array.from({ length: n }, (_, i) => generateEpisode(params, subject, i).episode);

let model: PhoneModel;
let score: TranscriptionScore;
let baseline: TranscriptionScore;
let onnxBytes: Uint8Array;
let sidecarText: string;

beforeAll(async () => {
  const train = [...episodes('s1', 7), ...episodes('s2', 7)];
  const test = episodes('s3', 4);
  const trained = trainPhoneModel(train, { seed: 3, epochs: 6, hidden: [48, 48] });
  onnxBytes = mlpToOnnx(trained.mlp);
  sidecarText = serializeSidecar(trained.sidecar);
  model = await loadPhoneModel(onnxBytes, sidecarText);
  const items = [];
  for (const e of test) {
    const duration = e.audio.channels[0].length / e.audio.sampleRate;
    items.push({ ref: e.phones, hyp: await transcribe(e.audio, model), duration });
  }
  score = poolScores(items);
  baseline = poolScores(
    items.map((it) => ({
      ...it,
      hyp: [{ label: 'sil' as const, intensity: null, start: 0, end: it.duration }],
    })),
  );
});

describe('transcription end to end on a tiny simulated corpus', () => {
  it('beats the majority-class (all silence) baseline by a clear margin on the held-out subject', () => {
    expect(baseline.frameAccuracy).toBeLessThan(0.6);
    expect(score.frameAccuracy).toBeGreaterThan(baseline.frameAccuracy + 0.15);
    expect(score.phoneErrorRate).toBeLessThan(baseline.phoneErrorRate - 0.3);
    expect(score.boundary.f1).toBeGreaterThan(0.5);
    // Intensity above chance on the frames both call non-silent.
    expect(score.intensityAccuracy).toBeGreaterThan(0.6);
  });

  it('the sidecar survives a JSON round trip (impossible log probabilities as null)', () => {
    const again = parseSidecar(sidecarText, 'phones.json');
    expect(again.segmentModel.logTransition).toEqual(model.sidecar.segmentModel.logTransition);
    expect(
      again.segmentModel.active.some((a) => !a)
        ? again.segmentModel.logPrior.includes(Number.NEGATIVE_INFINITY)
        : true,
    ).toBe(true);
    expect(serializeSidecar(again)).toBe(sidecarText);
  });

  it('training is reproducible: same episodes and seed give the same ONNX bytes', () => {
    const train = [...episodes('s1', 2), ...episodes('s2', 2)].map((e) => prepareEpisode(e));
    const a = mlpToOnnx(trainPhoneModel(train, { seed: 9, epochs: 2, hidden: [16] }).mlp);
    const b = mlpToOnnx(trainPhoneModel(train, { seed: 9, epochs: 2, hidden: [16] }).mlp);
    const c = mlpToOnnx(trainPhoneModel(train, { seed: 10, epochs: 2, hidden: [16] }).mlp);
    expect(Buffer.from(a).equals(Buffer.from(b))).toBe(true);
    expect(Buffer.from(a).equals(Buffer.from(c))).toBe(false);
  });
});

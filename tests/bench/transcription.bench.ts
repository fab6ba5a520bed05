/**
 * Transcription speed: 60 s of real laughter audio (the 48 kHz justforlaughs recording from
 * ../shared/real-laughs, repeated) through transcribe() with the shipped model, in Node.
 * Figures: the whole call, and its parts timed alone (pitch/energy, log-mel + stacking, ONNX
 * classifier, Viterbi), as real-time factors (audio seconds per wall second).
 */
import { readFileSync } from 'node:fs';
import { analyseAudio, extractFeatures } from '../../src/analysis/features.ts';
import { decodeWav } from '../../src/formats/wav.ts';
import { decodeSegments } from '../../src/transcription/duration-viterbi.ts';
import { baseFeatures, stackAll } from '../../src/transcription/frame-features.ts';
import { loadPhoneModelFile } from '../../src/transcription/node/load-model-file.ts';
import { transcribe } from '../../src/transcription/transcribe.ts';
import { type Bench, timeIt } from './bench-api.ts';

const WAV = '../shared/real-laughs/korymath_justforlaughs__example_audio.wav';

const bench: Bench = async ({ quick }) => {
  const seconds = quick ? 20 : 60;
  const src = decodeWav(new Uint8Array(readFileSync(WAV)), WAV);
  const fs = src.sampleRate;
  const n = Math.round(seconds * fs);
  const x = new Float32Array(n);
  const mono = src.channels[0];
  for (let i = 0; i < n; i++) x[i] = mono[i % mono.length];
  const audio = { sampleRate: fs, channels: [x] };
  const model = await loadPhoneModelFile('models/phones.onnx');
  await transcribe({ sampleRate: fs, channels: [x.subarray(0, fs)] }, model); // warm up ORT
  const whole = await timeIt(() => transcribe(audio, model), quick ? 1 : 2);
  // What the page's worker and npm run analyze do: the analysis is there, the transcription reuses it.
  const analysis = analyseAudio(audio, { fps: 125 });
  const after = await timeIt(() => transcribe(audio, model, { analysis }), quick ? 1 : 2);
  const acoustic = await timeIt(() => extractFeatures(audio, { fps: 125 }));
  const front = await timeIt(() => stackAll(baseFeatures(audio, acoustic.result)));
  const T = front.result.length / model.sidecar.inputDim;
  const clf = await timeIt(() => model.classifier.predict(front.result, T));
  const s = model.sidecar;
  const decode = await timeIt(() => decodeSegments(clf.result, T, s.segmentModel, s.decode));
  const rtf = (s: number) => seconds / s;
  await model.classifier.release();
  const note = `${seconds} s of ${fs / 1000} kHz real laughter (repeated)`;
  return [
    {
      id: 'transcription.realtime_factor',
      label: 'transcribe(): audio s per wall s',
      value: rtf(whole.seconds),
      unit: 'x real time',
      better: 'higher',
      note,
    },
    {
      id: 'transcription.seconds',
      label: `transcribe() of ${seconds} s`,
      value: whole.seconds,
      unit: 's',
      better: 'lower',
      note,
    },
    {
      id: 'transcription.after_analysis.seconds',
      label: `transcribe() of ${seconds} s, the analysis given (aim <= 0.2 s for 60 s)`,
      value: after.seconds,
      unit: 's',
      better: 'lower',
      note,
    },
    {
      id: 'transcription.pitch_energy.realtime_factor',
      label: 'part: extractFeatures (pitch, energy)',
      value: rtf(acoustic.seconds),
      unit: 'x real time',
      better: 'higher',
    },
    {
      id: 'transcription.front_end.realtime_factor',
      label: 'part: log-mel + deltas + context stacking',
      value: rtf(front.seconds),
      unit: 'x real time',
      better: 'higher',
    },
    {
      id: 'transcription.onnx.realtime_factor',
      label: 'part: ONNX frame classifier (onnxruntime-web, wasm)',
      value: rtf(clf.seconds),
      unit: 'x real time',
      better: 'higher',
    },
    {
      id: 'transcription.decode.realtime_factor',
      label: 'part: duration-aware Viterbi',
      value: rtf(decode.seconds),
      unit: 'x real time',
      better: 'higher',
    },
  ];
};
export default bench;

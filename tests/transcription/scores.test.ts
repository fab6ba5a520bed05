/** Phone confidence and the one-pass path from the analysis into the transcription. */
import { beforeAll, describe, expect, it } from 'vitest';
import { analyseAudio } from '../../src/analysis/features.ts';
import { Rng } from '../../src/core/prng.ts';
import type { AudioData } from '../../src/core/types.ts';
import { loadPhoneModelFile } from '../../src/transcription/node/load-model-file.ts';
import type { PhoneModel } from '../../src/transcription/phone-model.ts';
import { lowConfidenceStretches, transcribeDetailed } from '../../src/transcription/transcribe.ts';
import { DEFAULT_VOICE, renderVoice, type VoiceScore } from '../../src/voice/index.ts';

let model: PhoneModel;
beforeAll(async () => {
  model = await loadPhoneModelFile('models/phones.onnx');
});

/** Four h-a syllables at about 4.5 Hz after a pause, from the library voice. */
function laugh(): AudioData {
  const phones: VoiceScore['phones'] = [
    { label: 'sil', start: 0, end: 0.3, loudness: 0, airflow: 'none', f0: [0, 0, 0] },
  ];
  let t = 0.3;
  for (let k = 0; k < 4; k++) {
    phones.push({
      label: 'fricative',
      start: t,
      end: t + 0.07,
      loudness: 0.7,
      airflow: 'exhale',
      f0: [0, 0, 0],
    });
    phones.push({
      label: 'a',
      start: t + 0.07,
      end: t + 0.2,
      loudness: 0.8,
      airflow: 'exhale',
      f0: [300, 320, 290],
    });
    t += 0.22;
  }
  phones.push({ label: 'sil', start: t, end: t + 0.3, loudness: 0, airflow: 'none', f0: [0, 0, 0] });
  const r = renderVoice({ duration: t + 0.3, phones }, DEFAULT_VOICE, new Rng(7));
  return { sampleRate: r.sampleRate, channels: [r.samples] };
}

describe('transcription scores', () => {
  it('gives each phone a confidence and class posteriors that sum to 1', async () => {
    const d = await transcribeDetailed(laugh(), model);
    expect(d.scores.length).toBe(d.segments.length);
    expect(d.frameConfidence.length).toBe(d.nFrames);
    for (const [i, s] of d.scores.entries()) {
      const sum = Object.values(s.posterior).reduce((a, v) => a + (v as number), 0);
      expect(sum).toBeCloseTo(1, 4);
      expect(s.confidence).toBeCloseTo(s.posterior[d.segments[i].label] as number, 6);
      expect(s.minConfidence).toBeLessThanOrEqual(s.confidence + 1e-6);
      expect(s.confidence).toBeGreaterThanOrEqual(0);
      expect(s.confidence).toBeLessThanOrEqual(1);
    }
    expect(d.segments.some((s) => s.label !== 'sil')).toBe(true);
  });

  it('takes the analysis signal and features as they are (same result, no second pass)', async () => {
    const audio = laugh();
    const analysis = analyseAudio(audio, { fps: 125 });
    const a = await transcribeDetailed(audio, model);
    const b = await transcribeDetailed(audio, model, { analysis });
    expect(b.segments).toEqual(a.segments);
    expect(Array.from(b.posteriors)).toEqual(Array.from(a.posteriors));
    // The analysis is trusted: audio it did not see is not read at all.
    const c = await transcribeDetailed({ sampleRate: 8000, channels: [] }, model, { analysis });
    expect(c.segments).toEqual(a.segments);
  });

  it('finds the low-confidence stretches of a frame confidence track', () => {
    const c = new Float32Array(50).fill(0.9);
    c.fill(0.3, 10, 20);
    c.fill(0.4, 30, 31);
    const low = lowConfidenceStretches(c, 0.5, 3);
    expect(low.length).toBe(1);
    expect(low[0].start).toBeCloseTo(9.5 / 125, 9);
    expect(low[0].end).toBeCloseTo(19.5 / 125, 9);
    expect(low[0].meanConfidence).toBeCloseTo(0.3, 6);
  });
});

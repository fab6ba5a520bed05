/** Scores and helpers the voice renderers' tests share. */
import { extractFeatures } from '../../src/analysis/features.ts';
import type { VoiceScore } from '../../src/voice/index.ts';

/** sil, h, a (220 Hz), h, e (rising 200 -> 300 Hz), sil. */
export const SCORE: VoiceScore = {
  duration: 1.2,
  phones: [
    { label: 'sil', start: 0, end: 0.2, loudness: 0, airflow: 'none', f0: [0, 0, 0] },
    { label: 'fricative', start: 0.2, end: 0.3, loudness: 0.7, airflow: 'exhale', f0: [0, 0, 0] },
    { label: 'a', start: 0.3, end: 0.6, loudness: 0.8, airflow: 'exhale', f0: [220, 220, 220] },
    { label: 'fricative', start: 0.6, end: 0.7, loudness: 0.6, airflow: 'exhale', f0: [0, 0, 0] },
    { label: 'e', start: 0.7, end: 1.0, loudness: 0.6, airflow: 'exhale', f0: [200, 245, 300] },
    { label: 'sil', start: 1.0, end: 1.2, loudness: 0, airflow: 'none', f0: [0, 0, 0] },
  ],
};

export const rms = (x: Float32Array, a: number, b: number) => {
  let s = 0;
  const i0 = Math.round(a);
  const i1 = Math.round(b);
  for (let i = i0; i < i1; i++) s += x[i] * x[i];
  return Math.sqrt(s / (i1 - i0));
};

/** Praat's median F0 (Hz) of the voiced frames between t0 and t1 (s). */
export function medianPitch(samples: Float32Array, fs: number, t0: number, t1: number): number {
  const f = extractFeatures({ sampleRate: fs, channels: [samples] }, { fps: 125 });
  const v: number[] = [];
  for (let k = Math.ceil(t0 * 125); k < t1 * 125; k++) if (f.pitchHz[k] > 0) v.push(f.pitchHz[k]);
  v.sort((a, b) => a - b);
  return v[v.length >> 1];
}

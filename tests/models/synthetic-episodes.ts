/**
 * Small in-memory laughter-like episodes for model tests (no audio decoding): phone runs, an energy
 * envelope, pitch on voiced frames, and 6 motion streams that shake at 3-5 Hz with an amplitude that
 * grows with energy, on a slowly drifting posture.
 */
import type { Intensity, Phone } from '../../src/core/phonemes.ts';
import { Rng } from '../../src/core/prng.ts';
import { FPS, N_STREAMS } from '../../src/core/streams.ts';
import type { AudioFeatures, Episode, PhoneSegment } from '../../src/core/types.ts';

const PHONE_CHOICES: [Phone, Intensity | null][] = [
  ['sil', null],
  ['a', 'low'],
  ['a', 'high'],
  ['e', 'high'],
  ['fricative', 'low'],
];

export function syntheticEpisode(
  seed: number,
  seconds: number,
  subject = 's1',
): { episode: Episode; features: AudioFeatures } {
  const rng = new Rng(seed);
  const T = Math.round(seconds * FPS);
  const phones: PhoneSegment[] = [];
  let t = 0;
  while (t < seconds - 0.05) {
    const [label, intensity] = PHONE_CHOICES[rng.int(PHONE_CHOICES.length)];
    const d = Math.min(seconds - t, 0.25 + rng.next() * 0.9);
    phones.push({ label, intensity, start: t, end: t + d });
    t += d;
  }
  phones[phones.length - 1].end = seconds;
  const energyDb = new Float64Array(T);
  const pitchHz = new Float64Array(T);
  const streams = Array.from({ length: N_STREAMS }, () => new Float64Array(T));
  const freq = Array.from({ length: N_STREAMS }, () => 3 + 2 * rng.next());
  const phase = Array.from({ length: N_STREAMS }, () => 2 * Math.PI * rng.next());
  const offset = Array.from({ length: N_STREAMS }, () => rng.normal(0, 2));
  let ph = 0;
  for (let k = 0; k < T; k++) {
    const time = k / FPS;
    const p = phones.find((x) => time >= x.start && time < x.end) ?? phones[phones.length - 1];
    const loud = p.label === 'sil' ? 0 : p.intensity === 'high' ? 1 : 0.5;
    const env = loud * (0.6 + 0.4 * Math.sin(2 * Math.PI * 4 * time)) + 0.05 * rng.normal();
    energyDb[k] = 45 + 25 * env;
    pitchHz[k] = p.label === 'sil' || p.label === 'fricative' ? 0 : 180 + 60 * env;
    ph += 1 / FPS;
    for (let c = 0; c < N_STREAMS; c++) {
      const amp = 1 + 4 * Math.max(0, env);
      streams[c][k] = offset[c] + amp * Math.sin(2 * Math.PI * freq[c] * ph + phase[c]) + rng.normal(0, 0.2);
    }
  }
  const episode: Episode = {
    subject,
    id: `ep${seed}`,
    audio: { sampleRate: 16000, channels: [new Float32Array(0)] },
    phones,
    motion: { fps: FPS, streams },
  };
  return { episode, features: { fps: FPS, pitchHz, energyDb } };
}

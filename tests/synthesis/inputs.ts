/** Synthesis test input: random phones over the whole inventory (with gaps) and laughter-like pitch/energy. */
import { PHONES } from '../../src/core/phonemes.ts';
import { Rng } from '../../src/core/prng.ts';
import type { AudioFeatures, PhoneSegment } from '../../src/core/types.ts';

export function randomInput(
  seconds: number,
  seed: number,
): { phones: PhoneSegment[]; features: AudioFeatures } {
  const rng = new Rng(seed);
  const phones: PhoneSegment[] = [];
  let t = 0.3; // a leading gap (silence filler)
  while (t < seconds) {
    const label = PHONES[rng.int(PHONES.length)];
    const d = Math.min(seconds - t, 0.08 + 0.5 * rng.next());
    phones.push({
      label,
      intensity: label === 'sil' ? null : rng.next() < 0.5 ? 'low' : 'high',
      start: t,
      end: t + d,
    });
    t += d + (rng.next() < 0.1 ? 0.2 : 0); // and a few gaps
  }
  // Features a little shorter than the phones: the last frames take the neutral context.
  const n = Math.round((seconds - 0.5) * 125);
  const pitchHz = new Float64Array(n);
  const energyDb = new Float64Array(n);
  for (let k = 0; k < n; k++) {
    const pulse = Math.max(0, Math.sin((2 * Math.PI * 4.5 * k) / 125));
    energyDb[k] = 45 + 30 * pulse + rng.normal(0, 2);
    pitchHz[k] = pulse > 0.3 ? 180 + 200 * pulse * rng.next() : 0;
  }
  return { phones, features: { fps: 125, pitchHz, energyDb } };
}

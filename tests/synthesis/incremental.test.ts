/**
 * Frame-by-frame synthesis (incremental.ts) and face (incremental-face.ts) against the offline ones
 * for the same phones: the same generators and the same motion statistics, the face the same curves.
 */
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { generatorKey } from '../../src/core/phonemes.ts';
import type { AudioFeatures, PhoneSegment } from '../../src/core/types.ts';
import { synthesizeFace } from '../../src/face/synthesize-face.ts';
import { parseBundle } from '../../src/models/bundle.ts';
import { IncrementalFace } from '../../src/synthesis/incremental-face.ts';
import { IncrementalSynthesizer } from '../../src/synthesis/incremental.ts';
import { synthesize } from '../../src/synthesis/synthesize.ts';
import { randomInput } from './inputs.ts';

const shipped = parseBundle(readFileSync('models/default.json', 'utf8'), 'models/default.json');

/** The phone under each frame (synthesize.ts planSegments' rounding; gaps are silence). */
function framePhones(phones: PhoneSegment[], n: number): PhoneSegment[] {
  const out: PhoneSegment[] = Array.from({ length: n }, () => ({
    label: 'sil',
    intensity: null,
    start: 0,
    end: 0,
  }));
  for (const p of phones)
    for (let k = Math.round(p.start * 125); k < Math.min(n, Math.round(p.end * 125)); k++) out[k] = p;
  return out;
}

function stepAll(
  synth: IncrementalSynthesizer,
  phones: PhoneSegment[],
  f: AudioFeatures,
  n: number,
): Float64Array[] {
  const per = framePhones(phones, n);
  const streams = Array.from({ length: 6 }, () => new Float64Array(n));
  const put = (fr: { index: number; angles: Float64Array }) => {
    for (let c = 0; c < 6; c++) streams[c][fr.index] = fr.angles[c];
  };
  for (let k = 0; k < n; k++) {
    const fr = synth.push(
      generatorKey(per[k].label, per[k].intensity),
      f.pitchHz[k] ?? 0,
      f.energyDb[k] ?? -100,
    );
    if (fr) put(fr);
  }
  for (const fr of synth.flush()) put(fr);
  return streams;
}

const sd = (x: Float64Array) => {
  const m = x.reduce((a, b) => a + b, 0) / x.length;
  return Math.sqrt(x.reduce((a, b) => a + (b - m) ** 2, 0) / x.length);
};
/** RMS of the frame-to-frame change: how much the motion moves. */
const speed = (x: Float64Array) => {
  let s = 0;
  for (let i = 1; i < x.length; i++) s += (x[i] - x[i - 1]) ** 2;
  return Math.sqrt(s / (x.length - 1));
};

describe('IncrementalSynthesizer', () => {
  const { phones, features } = randomInput(40, 3);
  const n = Math.round(phones[phones.length - 1].end * 125);

  it('gives every frame once, deterministic for a seed, another take for another seed', () => {
    const a = stepAll(
      new IncrementalSynthesizer(shipped, { model: 'ctplhmm', seed: 5 }),
      phones,
      features,
      n,
    );
    const b = stepAll(
      new IncrementalSynthesizer(shipped, { model: 'ctplhmm', seed: 5 }),
      phones,
      features,
      n,
    );
    const c = stepAll(
      new IncrementalSynthesizer(shipped, { model: 'ctplhmm', seed: 6 }),
      phones,
      features,
      n,
    );
    expect(a).toEqual(b);
    expect(a[3]).not.toEqual(c[3]);
    for (const s of a) for (const v of s) expect(Number.isFinite(v)).toBe(true);
  });

  it('moves as much as the offline synthesis of the same phones (shipped CTPLHMM)', () => {
    const live = stepAll(
      new IncrementalSynthesizer(shipped, { model: 'ctplhmm', seed: 1, smoothHalf: 1 }),
      phones,
      features,
      n,
    );
    const offline = synthesize(shipped, { phones, features }, { model: 'ctplhmm', seed: 1 });
    for (const c of [0, 3]) {
      const ratioSd = sd(live[c]) / sd(offline.streams[c]);
      const ratioSpeed = speed(live[c]) / speed(offline.streams[c]);
      console.log(
        `stream ${c}: sd ratio live/offline ${ratioSd.toFixed(2)}, speed ratio ${ratioSpeed.toFixed(2)}`,
      );
      expect(ratioSd).toBeGreaterThan(0.6);
      expect(ratioSd).toBeLessThan(1.6);
      // No pchip and a narrower smoothing: a little more frame-to-frame movement, not a different motion.
      expect(ratioSpeed).toBeGreaterThan(0.6);
      expect(ratioSpeed).toBeLessThan(2.5);
    }
  });

  it('holds the rest pose at expressiveness 0, and works with a restart bundle too', () => {
    const still = stepAll(
      new IncrementalSynthesizer(shipped, { model: 'tplhmm', seed: 2, expressiveness: 0 }),
      phones,
      features,
      400,
    );
    for (const s of still) expect(Math.max(...s) - Math.min(...s)).toBeLessThan(1e-9);
    // The paper's restart bundles: each phone starts from the state nearest the last value, posture steps followed.
    const restart = { ...shipped, chainState: 'restart' as const };
    const r = stepAll(new IncrementalSynthesizer(restart, { model: 'lhmm', seed: 2 }), phones, features, 600);
    expect(sd(r[3])).toBeGreaterThan(0);
    for (const s of r) for (const v of s) expect(Number.isFinite(v)).toBe(true);
  });
});

describe('IncrementalFace', () => {
  it('makes the offline face frame by frame (same targets, followers, blinks)', () => {
    // Frame-aligned phones and a constant energy: then nothing needs the future.
    const phones: PhoneSegment[] = [];
    const labels = ['sil', 'a', 'e', 'fricative', 'o', 'sil', 'cackle', 'ne'] as const;
    let k = 0;
    for (let i = 0; i < 40; i++) {
      const len = 6 + ((i * 7) % 23);
      const label = labels[i % labels.length];
      phones.push({
        label,
        intensity: label === 'sil' ? null : i % 3 ? 'high' : 'low',
        start: k / 125,
        end: (k + len) / 125,
      });
      k += len;
    }
    const energyDb = new Float64Array(k).fill(60);
    const offline = synthesizeFace(phones, { seed: 4, fps: 125, energyDb, duration: k / 125 });
    const face = new IncrementalFace({ seed: 4, fps: 125 });
    const per = framePhones(phones, k);
    const maxDiff = new Array<number>(offline.names.length).fill(0);
    for (let t = 0; t < k; t++) {
      const w = face.push(per[t].label, per[t].intensity, 60);
      for (let i = 0; i < w.length; i++)
        maxDiff[i] = Math.max(maxDiff[i], Math.abs(w[i] - offline.values[i][t]));
    }
    console.log(offline.names.map((n, i) => `${n} ${maxDiff[i].toExponential(1)}`).join(', '));
    offline.names.forEach((name, i) => {
      // The offline blink ends a frame early when its end rounds down: one frame of the opening slope.
      expect(maxDiff[i]).toBeLessThan(name.startsWith('eyeBlink') ? 1 / (125 * 0.11) : 1e-6);
    });
  });
});

import { describe, expect, it } from 'vitest';
import type { PhoneSegment } from '../../src/core/types.ts';
import { sampleFace } from '../../src/face/face-shapes.ts';
import { synthesizeFace } from '../../src/face/synthesize-face.ts';

/** A laugh: 1 s silence, a bout of h-a pulses (high intensity), a low bout, then silence. */
function laugh(): PhoneSegment[] {
  const out: PhoneSegment[] = [{ label: 'sil', intensity: null, start: 0, end: 1 }];
  let t = 1;
  for (let i = 0; i < 8; i++) {
    const high = i < 5;
    out.push({ label: 'fricative', intensity: high ? 'high' : 'low', start: t, end: t + 0.1 });
    out.push({ label: 'a', intensity: high ? 'high' : 'low', start: t + 0.1, end: t + 0.21 });
    t += 0.21;
  }
  out.push({ label: 'sil', intensity: null, start: t, end: t + 6 });
  return out;
}

describe('synthesizeFace', () => {
  it('is deterministic for a seed and differs across seeds (blinks)', () => {
    const a = synthesizeFace(laugh(), { seed: 3 });
    const b = synthesizeFace(laugh(), { seed: 3 });
    const c = synthesizeFace(laugh(), { seed: 4 });
    expect(a.values.map((v) => Array.from(v))).toEqual(b.values.map((v) => Array.from(v)));
    const blink = a.names.indexOf('eyeBlinkLeft');
    expect(Array.from(a.values[blink])).not.toEqual(Array.from(c.values[blink]));
  });

  it('keeps every weight in [0, 1] and covers the phones', () => {
    const f = synthesizeFace(laugh(), { seed: 1 });
    const dur = laugh().at(-1)!.end;
    expect(f.values[0].length).toBe(Math.ceil(dur * f.fps));
    for (const v of f.values) for (const x of v) expect(x >= 0 && x <= 1).toBe(true);
  });

  it('opens the jaw on vowels, not in silence, and more on loud frames', () => {
    const phones = laugh();
    const f = synthesizeFace(phones, { seed: 1 });
    const vowelMid = phones.filter((p) => p.label === 'a').map((p) => (p.start + p.end) / 2);
    const jawVowel = vowelMid.map((t) => sampleFace(f, 'jawOpen', t + 0.03));
    expect(Math.min(...jawVowel.slice(0, 5))).toBeGreaterThan(0.4);
    expect(sampleFace(f, 'jawOpen', 0.5)).toBeLessThan(0.01);
    expect(sampleFace(f, 'jawOpen', 6)).toBeLessThan(0.01);
    // Same phones, energy 20 dB lower on the second half of the bout => smaller openings there.
    const fps = 125;
    const energy = new Float64Array(Math.ceil(phones.at(-1)!.end * fps)).fill(70);
    for (let k = Math.round(1.84 * fps); k < Math.round(2.7 * fps); k++) energy[k] = 50;
    const fe = synthesizeFace(phones, { seed: 1, energyDb: energy, energyFps: fps });
    const loud = sampleFace(fe, 'jawOpen', vowelMid[2] + 0.03);
    const quiet = sampleFace(fe, 'jawOpen', vowelMid[5] + 0.03);
    expect(loud).toBeGreaterThan(quiet + 0.15);
  });

  it('smiles and squints through the laugh, raises the brows only when it is intense', () => {
    const f = synthesizeFace(laugh(), { seed: 1 });
    expect(sampleFace(f, 'mouthSmileLeft', 0.5)).toBeLessThan(0.2);
    expect(sampleFace(f, 'mouthSmileLeft', 2.5)).toBeGreaterThan(0.6);
    expect(sampleFace(f, 'cheekSquintRight', 2.2)).toBeGreaterThan(0.4);
    expect(sampleFace(f, 'eyeSquintLeft', 2.2)).toBeGreaterThan(0.3);
    expect(sampleFace(f, 'browInnerUp', 2.0)).toBeGreaterThan(0.15);
    const low: PhoneSegment[] = laugh().map((p) => (p.intensity ? { ...p, intensity: 'low' } : p));
    const fl = synthesizeFace(low, { seed: 1 });
    const browLow = Math.max(...fl.values[fl.names.indexOf('browInnerUp')]);
    expect(browLow).toBeLessThan(0.01);
  });

  it('blinks every few seconds, each blink short', () => {
    const phones: PhoneSegment[] = [{ label: 'sil', intensity: null, start: 0, end: 60 }];
    const f = synthesizeFace(phones, { seed: 9 });
    const v = f.values[f.names.indexOf('eyeBlinkLeft')];
    const onsets: number[] = [];
    for (let k = 1; k < v.length; k++) if (v[k] > 0.5 && v[k - 1] <= 0.5) onsets.push(k / f.fps);
    expect(onsets.length).toBeGreaterThan(8);
    expect(onsets.length).toBeLessThan(30);
    let closed = 0;
    for (const x of v) if (x > 0.5) closed++;
    expect(closed / f.fps / onsets.length).toBeLessThan(0.2);
  });
});

import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { parseBvh } from '../../src/formats/bvh.ts';
import { bvhToMotion } from '../../src/formats/bvh-motion.ts';
import { readLaughTextGrid } from '../../src/formats/laugh-textgrid.ts';
import {
  MAX_BVH_DEPTH,
  MAX_DURATION_S,
  MAX_POSTURE_WINDOW,
  MAX_TEXT_BYTES,
} from '../../src/formats/limits.ts';
import { readMotionCsv } from '../../src/formats/motion-csv.ts';
import { type IntervalTier, parseTextGrid, writeTextGrid } from '../../src/formats/textgrid.ts';
import { audioWarnings, decodeWav, encodeWav } from '../../src/formats/wav.ts';
import { preview } from '../../src/formats/zod-issue.ts';
import { parseBundle } from '../../src/models/bundle.ts';
import { parseManifest } from '../../src/study/manifest.ts';
import { formatError } from './format-error.ts';

const HEADER = 'time_s,head_pitch,head_yaw,head_roll,torso_pitch,torso_yaw,torso_roll';

/** A BVH rig Hips > Spine > Head with `extra` further joints nested below Head. */
function nestedBvh(extra: number, frames: number, frameTime: number): string {
  const open: string[] = [
    'HIERARCHY',
    'ROOT Hips',
    '{',
    'OFFSET 0 0 0',
    'CHANNELS 3 Zrotation Xrotation Yrotation',
  ];
  const names = ['Spine', 'Head', ...Array.from({ length: extra }, (_, i) => `J${i}`)];
  for (const n of names)
    open.push(`JOINT ${n}`, '{', 'OFFSET 0 1 0', 'CHANNELS 3 Zrotation Xrotation Yrotation');
  const close = Array.from({ length: names.length + 1 }, () => '}');
  const row = Array.from({ length: 3 * (names.length + 1) }, () => '0').join(' ');
  const motion = ['MOTION', `Frames: ${frames}`, `Frame Time: ${frameTime}`];
  for (let f = 0; f < frames; f++) motion.push(row);
  return `${[...open, ...close, ...motion].join('\n')}\n`;
}

describe('input limits (each breach is a FormatError naming file, place and limit)', () => {
  it('motion CSV: a time of 1e5 s or 1.797e308 s is refused before the resampled grid is allocated', () => {
    for (const t of ['1e5', '1.797e308']) {
      const csv = `${HEADER}\n0,0,0,0,0,0,0\n${t},0,0,0,0,0,0\n`;
      const e = formatError(() => readMotionCsv(csv, 'm.csv'));
      expect(e.message).toContain('m.csv: line 3, column 1 (time_s)');
      expect(e.message).toContain(`within +-${MAX_DURATION_S} s (input limit)`);
    }
    // Within the limit the same two rows read (and resample to 125 fps).
    const ok = readMotionCsv(`${HEADER}\n0,0,0,0,0,0,0\n2,1,0,0,0,0,0\n`, 'm.csv');
    expect(ok.streams[0].length).toBe(251);
  });

  it('BVH: 5,000 nested joints fail with a FormatError (no stack overflow); deep but allowed nesting reads', () => {
    const e = formatError(() => parseBvh(nestedBvh(5000, 1, 0.008), 'deep.bvh'));
    expect(e.message).toContain(`nested at most ${MAX_BVH_DEPTH} deep (input limit)`);
    expect(e.message).toMatch(/^deep\.bvh: line \d+:/);
    const bvh = parseBvh(nestedBvh(MAX_BVH_DEPTH - 3, 2, 0.008), 'ok.bvh');
    expect(bvh.joints.length).toBe(MAX_BVH_DEPTH);
    expect(bvh.joints[MAX_BVH_DEPTH - 1].parent).toBe(MAX_BVH_DEPTH - 2);
  });

  it('BVH: frames x frame time is bounded (Frame Time: 10 cannot expand a small file to hours)', () => {
    const text = nestedBvh(0, 400, 10);
    expect(text.length).toBeLessThan(16_000);
    const e = formatError(() =>
      bvhToMotion(parseBvh(text, 'slow.bvh'), {
        mapping: { name: 't', pelvis: 'Hips', torso: 'Spine', head: 'Head' },
      }),
    );
    expect(e.message).toContain('slow.bvh: line');
    expect(e.message).toContain(`a duration of at most ${MAX_DURATION_S} s (input limit)`);
    expect(e.message).toContain('found 3990.00 s');
    const ok = parseBvh(nestedBvh(0, 40, 10), 'ok.bvh');
    expect(ok.frameCount).toBe(40);
  });

  it('BVH and CSV: values beyond 1e9 are refused', () => {
    expect(
      formatError(() => parseBvh(nestedBvh(0, 1, 0.008).replace('OFFSET 0 1 0', 'OFFSET 0 1e300 0'), 'b.bvh'))
        .message,
    ).toContain('input limit');
    expect(formatError(() => readMotionCsv(`${HEADER}\n0,1e12,0,0,0,0,0\n`, 'm.csv')).message).toContain(
      'line 2, column 2 (head_pitch): expected an angle of magnitude at most 1000000000 (input limit)',
    );
  });

  it('text readers refuse inputs beyond the size limit before decoding', () => {
    const big = { length: MAX_TEXT_BYTES + 1 } as unknown as string;
    expect(formatError(() => readMotionCsv(big, 'big.csv')).message).toContain(
      'big.csv: byte 0: expected a file of at most',
    );
  });

  it('TextGrid: tiers that do not line up are aligned in O(n log n) (1 MB+ in well under a second)', () => {
    const n = 50_000;
    const phones: IntervalTier = {
      kind: 'interval',
      name: 'phones',
      xmin: 0,
      xmax: n / 20,
      intervals: Array.from({ length: n }, (_, k) => ({ xmin: k / 20, xmax: (k + 1) / 20, text: '' })),
    };
    // An intensity tier of zero-length intervals: no phone midpoint falls in any of them, which made the
    // old forward-then-wrap scan visit the whole tier for every phone.
    const intensity: IntervalTier = {
      kind: 'interval',
      name: 'intensity',
      xmin: 0,
      xmax: n / 20,
      intervals: Array.from({ length: n }, () => ({ xmin: 0, xmax: 0, text: '' })),
    };
    const text = writeTextGrid({ xmin: 0, xmax: n / 20, tiers: [phones, intensity] }, { format: 'short' });
    expect(text.length).toBeGreaterThan(1_000_000);
    // The alignment alone, in CPU time (the machine is shared): quadratic, it took about a minute.
    const tg = parseTextGrid(text, 'big.TextGrid');
    const c0 = process.cpuUsage();
    const r = readLaughTextGrid(tg, 'big.TextGrid');
    const c = process.cpuUsage(c0);
    expect((c.user + c.system) / 1000).toBeLessThan(1000);
    expect(r.phones.length).toBe(n);
  });

  it('TextGrid: phone times beyond the duration limit are refused', () => {
    const tg = writeTextGrid({
      xmin: 0,
      xmax: 1e7,
      tiers: [
        {
          kind: 'interval',
          name: 'phones',
          xmin: 0,
          xmax: 1e7,
          intervals: [{ xmin: 0, xmax: 1e7, text: '' }],
        },
      ],
    });
    expect(formatError(() => readLaughTextGrid(tg, 'long.TextGrid')).message).toContain(
      `long.TextGrid: tier "phones", interval 1 (0-10000000 s): expected times within +-${MAX_DURATION_S} s (input limit)`,
    );
  });

  it('bundle and manifest: a deeply nested format/version value gives a short message, no stack overflow', () => {
    const deep = `${'['.repeat(100_000)}${']'.repeat(100_000)}`;
    const b = formatError(() => parseBundle(`{"format":${deep}}`, 'b.json'));
    expect(b.message).toBe('b.json: format: expected "laughmotion-bundle", found an array of 1 item');
    const m1 = formatError(() => parseManifest(`{"format":${deep}}`, 'm.json'));
    expect(m1.message).toBe('m.json: format: expected "laughmotion-study", found an array of 1 item');
    const m2 = formatError(() =>
      parseManifest(`{"format":"laughmotion-study","version":{"a":${deep}}}`, 'm.json'),
    );
    expect(m2.message).toContain('m.json: version: expected 1');
    expect(m2.message).toContain('found an object with fields a');
    expect(preview('x'.repeat(10_000)).length).toBeLessThan(100);
  });

  describe('bundle: postureWindow and fallback.to', () => {
    const shipped = JSON.parse(readFileSync('models/default.json', 'utf8'));
    it(`postureWindow above ${MAX_POSTURE_WINDOW} frames is refused`, () => {
      const e = formatError(() =>
        parseBundle(JSON.stringify({ ...shipped, postureWindow: 2 ** 31 - 1 }), 'b.json'),
      );
      expect(e.message).toContain('b.json: postureWindow: expected');
    });
    it('a frame rate of 125 MHz is refused (synthesis would allocate 125 M frames a second)', () => {
      const e = formatError(() => parseBundle(JSON.stringify({ ...shipped, fps: 125e6 }), 'b.json'));
      expect(e.message).toContain('b.json: fps: expected a frame rate in (0, 1000]');
    });
    for (const to of ['constructor', 'toString', '__proto__', 'hasOwnProperty']) {
      it(`fallback.to "${to}" is not a generator`, () => {
        const key = Object.keys(shipped.generators)[0];
        const generators = {
          ...shipped.generators,
          [key]: { ...shipped.generators[key], fallback: { to, reason: 'x' } },
        };
        const e = formatError(() => parseBundle(JSON.stringify({ ...shipped, generators }), 'b.json'));
        expect(e.message).toBe(
          `b.json: generators[${JSON.stringify(key)}].fallback.to: expected a trained generator, found "${to}"`,
        );
      });
    }
  });
});

describe('audio warnings (not errors)', () => {
  const tone = (n: number, g: number) => Float32Array.from({ length: n }, (_, i) => g * Math.sin(i / 5));
  it('float samples at +-100 are kept as they are, with a warning', () => {
    const bytes = encodeWav({ sampleRate: 16000, channels: [tone(1600, 100)] }, { bitDepth: '32f' });
    const warnings: string[] = [];
    const a = decodeWav(bytes, 'loud.wav', { onWarning: (w) => warnings.push(w) });
    expect(warnings).toHaveLength(1);
    expect(warnings[0]).toMatch(/^loud\.wav: channel 1: \d+ sample\(s\) outside \[-1, 1\] \(peak 100\.0/);
    expect(a).toEqual(decodeWav(bytes, 'loud.wav'));
  });
  it('a stereo file with one channel inverted warns that the channels cancel', () => {
    const x = tone(1600, 0.5);
    const y = x.map((v) => -v);
    expect(audioWarnings({ sampleRate: 16000, channels: [x, y] }, 'inv.wav')).toEqual([
      expect.stringMatching(/^inv\.wav: the 2 channels cancel when mixed to mono .*inverted\?$/),
    ]);
  });
  it('ordinary stereo, mono and silence give no warning', () => {
    const x = tone(1600, 0.5);
    expect(audioWarnings({ sampleRate: 16000, channels: [x, x.map((v) => 0.5 * v)] }, 'a.wav')).toEqual([]);
    expect(audioWarnings({ sampleRate: 16000, channels: [x] }, 'a.wav')).toEqual([]);
    const z = new Float32Array(1600);
    expect(audioWarnings({ sampleRate: 16000, channels: [z, z] }, 'a.wav')).toEqual([]);
  });
  it(`WAV longer than ${MAX_DURATION_S} s is refused`, () => {
    const frames = 8000 * (MAX_DURATION_S + 1);
    const bytes = new Uint8Array(44 + frames);
    const dv = new DataView(bytes.buffer);
    bytes.set([82, 73, 70, 70], 0);
    dv.setUint32(4, 36 + frames, true);
    bytes.set([87, 65, 86, 69, 102, 109, 116, 32], 8);
    dv.setUint32(16, 16, true);
    dv.setUint16(20, 1, true);
    dv.setUint16(22, 1, true);
    dv.setUint32(24, 8000, true);
    dv.setUint32(28, 8000, true);
    dv.setUint16(32, 1, true);
    dv.setUint16(34, 8, true);
    bytes.set([100, 97, 116, 97], 36);
    dv.setUint32(40, frames, true);
    expect(formatError(() => decodeWav(bytes, 'long.wav')).message).toBe(
      `long.wav: chunk "data" at byte 36: expected a duration of at most ${MAX_DURATION_S} s (input limit), found 3601.00 s`,
    );
  });
});

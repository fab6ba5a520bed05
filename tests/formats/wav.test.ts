import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { FormatError } from '../../src/core/errors.ts';
import { Rng } from '../../src/core/prng.ts';
import type { AudioData } from '../../src/core/types.ts';
import { decodeWav, encodeWav, type WavBitDepth } from '../../src/formats/wav.ts';
import { formatError } from './format-error.ts';

// WAV files built byte by byte here, independently of the code under test.
const ascii = (s: string) => Array.from(s, (c) => c.charCodeAt(0));
function chunk(id: string, body: number[]): number[] {
  const n = body.length;
  return [...ascii(id), n & 255, (n >> 8) & 255, (n >> 16) & 255, n >>> 24, ...body, ...(n & 1 ? [0] : [])];
}
const u16 = (v: number) => [v & 255, (v >> 8) & 255];
const u32 = (v: number) => [v & 255, (v >> 8) & 255, (v >> 16) & 255, (v >>> 24) & 255];
function fmtBody(
  tag: number,
  ch: number,
  rate: number,
  bits: number,
  blockAlign = (ch * bits) / 8,
): number[] {
  return [...u16(tag), ...u16(ch), ...u32(rate), ...u32(rate * blockAlign), ...u16(blockAlign), ...u16(bits)];
}
function wav(chunks: number[][]): Uint8Array {
  const body = [...ascii('WAVE'), ...chunks.flat()];
  return Uint8Array.from([...ascii('RIFF'), ...u32(body.length), ...body]);
}
const le16 = (v: number) => u16(v & 0xffff);
const le24 = (v: number) => [v & 255, (v >> 8) & 255, (v >> 16) & 255];
const f32 = (v: number) => Array.from(new Uint8Array(Float32Array.of(v).buffer));
const f64 = (v: number) => Array.from(new Uint8Array(Float64Array.of(v).buffer));

describe('decodeWav on hand-made files', () => {
  it('16-bit stereo (interleaved), with a LIST chunk of odd size before the data', () => {
    const data = [0, 16384, -32768, 32767].flatMap(le16);
    const a = decodeWav(
      wav([chunk('fmt ', fmtBody(1, 2, 44100, 16)), chunk('LIST', ascii('INFOx')), chunk('data', data)]),
      'a.wav',
    );
    expect(a.sampleRate).toBe(44100);
    expect(Array.from(a.channels[0])).toEqual([0, -1]);
    expect(Array.from(a.channels[1])).toEqual([0.5, Math.fround(32767 / 32768)]);
  });
  it('8-bit unsigned PCM', () => {
    const a = decodeWav(
      wav([chunk('fmt ', fmtBody(1, 1, 8000, 8)), chunk('data', [128, 255, 0, 64])]),
      'b.wav',
    );
    expect(Array.from(a.channels[0])).toEqual([0, 127 / 128, -1, -0.5]);
  });
  it('24-bit and 32-bit PCM', () => {
    const a = decodeWav(
      wav([chunk('fmt ', fmtBody(1, 1, 96000, 24)), chunk('data', [0x400000, -0x800000, -1].flatMap(le24))]),
      'c.wav',
    );
    expect(Array.from(a.channels[0])).toEqual([0.5, -1, Math.fround(-1 / 8388608)]);
    const b = decodeWav(
      wav([chunk('fmt ', fmtBody(1, 1, 48000, 32)), chunk('data', [...u32(0x40000000), ...u32(0x80000000)])]),
      'd.wav',
    );
    expect(Array.from(b.channels[0])).toEqual([0.5, -1]);
  });
  it('float 32 and 64, and WAVE_FORMAT_EXTENSIBLE with a PCM subformat', () => {
    const a = decodeWav(
      wav([chunk('fmt ', fmtBody(3, 1, 22050, 32)), chunk('data', [0.25, -0.75].flatMap(f32))]),
      'e.wav',
    );
    expect(Array.from(a.channels[0])).toEqual([0.25, -0.75]);
    const b = decodeWav(
      wav([chunk('fmt ', fmtBody(3, 1, 22050, 64)), chunk('data', [0.1].flatMap(f64))]),
      'f.wav',
    );
    expect(b.channels[0][0]).toBe(Math.fround(0.1));
    const pcmGuid = [1, 0, 0, 0, 0, 0, 0x10, 0, 0x80, 0, 0, 0xaa, 0, 0x38, 0x9b, 0x71];
    const ext = [...fmtBody(0xfffe, 1, 16000, 16), ...u16(22), ...u16(16), ...u32(4), ...pcmGuid];
    const c = decodeWav(wav([chunk('fmt ', ext), chunk('data', [8192].flatMap(le16))]), 'g.wav');
    expect(Array.from(c.channels[0])).toEqual([0.25]);
  });
  it('a real recording (../shared/real-laughs): rate, length and samples as read by hand', () => {
    const bytes = new Uint8Array(
      readFileSync('../shared/real-laughs/korymath_justforlaughs__example_audio.wav'),
    );
    const a = decodeWav(bytes, 'real.wav');
    expect(a.sampleRate).toBe(48000);
    expect(a.channels.length).toBe(1);
    expect(a.channels[0].length / 48000).toBeCloseTo(5.29, 2);
    const dv = new DataView(bytes.buffer, bytes.byteOffset);
    let p = 12;
    while (String.fromCharCode(...bytes.subarray(p, p + 4)) !== 'data') p += 8 + dv.getUint32(p + 4, true);
    for (let i = 0; i < 2000; i += 97)
      expect(a.channels[0][i]).toBe(dv.getInt16(p + 8 + 2 * i, true) / 32768);
  });
});

describe('encodeWav / decodeWav round trip', () => {
  const depths: WavBitDepth[] = [8, 16, 24, 32, '32f', '64f'];
  for (const rate of [8000, 44100, 192000]) {
    for (const nch of [1, 2]) {
      for (const depth of depths) {
        it(`${depth} bit, ${nch} ch, ${rate} Hz`, () => {
          const rng = new Rng(`${rate}-${nch}-${depth}`);
          const n = 500;
          const audio: AudioData = {
            sampleRate: rate,
            channels: Array.from({ length: nch }, () =>
              Float32Array.from({ length: n }, () => rng.uniform(-1, 1)),
            ),
          };
          audio.channels[0][0] = -1;
          audio.channels[0][1] = 0;
          const bytes = encodeWav(audio, { bitDepth: depth });
          // the hand-written codec and the wavefile package agree byte for byte and sample for sample
          expect(encodeWav(audio, { bitDepth: depth, engine: 'wavefile' })).toEqual(bytes);
          const back = decodeWav(bytes, 'rt.wav');
          expect(decodeWav(bytes, 'rt.wav', { engine: 'wavefile' })).toEqual(back);
          expect(back.sampleRate).toBe(rate);
          expect(back.channels.length).toBe(nch);
          // Half an LSB, except above the largest positive code (full - 1) / full, which clips.
          const full = typeof depth === 'number' ? 2 ** (depth - 1) : 0;
          const tol = full ? 0.5 / full + 1e-7 : 0;
          for (let c = 0; c < nch; c++) {
            expect(back.channels[c].length).toBe(n);
            let worst = 0;
            for (let i = 0; i < n; i++) {
              const x = audio.channels[c][i];
              const ref = full && x > (full - 1) / full ? (full - 1) / full : x;
              worst = Math.max(worst, Math.abs(back.channels[c][i] - ref));
            }
            expect(worst).toBeLessThanOrEqual(tol);
          }
          expect(back.channels[0][0]).toBe(-1);
          expect(back.channels[0][1]).toBe(0);
        });
      }
    }
  }
  it('more than two channels', () => {
    const audio: AudioData = {
      sampleRate: 48000,
      channels: [0.1, -0.2, 0.3, -0.4, 0.5].map((v) => Float32Array.of(v, -v, v / 2)),
    };
    for (const depth of [16, 24, '32f'] as const) {
      const bytes = encodeWav(audio, { bitDepth: depth });
      const back = decodeWav(bytes, 'five.wav');
      expect(decodeWav(bytes, 'five.wav', { engine: 'wavefile' })).toEqual(back);
      expect(back.channels.length).toBe(5);
      for (let c = 0; c < 5; c++)
        for (let i = 0; i < 3; i++) expect(back.channels[c][i]).toBeCloseTo(audio.channels[c][i], 4);
    }
  });
  it('odd-length 8-bit data gets the RIFF pad byte', () => {
    const bytes = encodeWav({ sampleRate: 8000, channels: [Float32Array.of(0, 0.5, -0.5)] }, { bitDepth: 8 });
    expect(bytes.length).toBe(44 + 3 + 1);
    expect(Array.from(decodeWav(bytes, 'odd.wav').channels[0])).toEqual([0, 0.5, -0.5]);
  });
  it('clips samples beyond full scale for integer depths', () => {
    const back = decodeWav(encodeWav({ sampleRate: 8000, channels: [Float32Array.of(1.5, -2, 1)] }), 'c.wav');
    expect(Array.from(back.channels[0])).toEqual([
      Math.fround(32767 / 32768),
      -1,
      Math.fround(32767 / 32768),
    ]);
  });
  it('empty audio', () => {
    const back = decodeWav(encodeWav({ sampleRate: 16000, channels: [new Float32Array(0)] }), 'e.wav');
    expect(back.channels[0].length).toBe(0);
  });
});

describe('decodeWav errors name file and byte offset or chunk', () => {
  const good = wav([
    chunk('fmt ', fmtBody(1, 1, 44100, 16)),
    chunk('data', [1, 2, 3, 4, 5, 6].flatMap(le16)),
  ]);
  it('zero-length, tiny, text named .wav, other RIFF forms', () => {
    expect(formatError(() => decodeWav(new Uint8Array(0), 'z.wav')).message).toBe(
      'z.wav: byte 0: expected a RIFF/WAVE file, found an empty file',
    );
    expect(formatError(() => decodeWav(good.subarray(0, 7), 't.wav')).message).toContain(
      't.wav: byte 0: expected a 12-byte',
    );
    const text = new TextEncoder().encode('time_s,head_pitch\n0,1\n');
    expect(formatError(() => decodeWav(text, 'notes.wav')).message).toBe(
      'notes.wav: byte 0: expected "RIFF", found "time"',
    );
    const avi = good.slice();
    avi.set(ascii('AVI '), 8);
    expect(formatError(() => decodeWav(avi, 'v.wav')).message).toContain(
      'v.wav: byte 8: expected form type "WAVE"',
    );
    const rifx = good.slice();
    rifx.set(ascii('RIFX'), 0);
    expect(formatError(() => decodeWav(rifx, 'x.wav')).message).toContain('RIFX');
  });
  it('truncated data chunk names the chunk and its offset', () => {
    const e = formatError(() => decodeWav(good.subarray(0, good.length - 3), 'cut.wav'));
    expect(e.message).toBe(
      'cut.wav: chunk "data" at byte 36: expected 12 bytes of samples (file truncated?), found 9 bytes left',
    );
    const e2 = formatError(() => decodeWav(good.subarray(0, 30), 'cut2.wav'));
    expect(e2.message).toContain('chunk "fmt " at byte 12');
  });
  it('missing chunks, compressed formats, absurd channel counts and rates', () => {
    expect(formatError(() => decodeWav(wav([chunk('data', [0, 0])]), 'a.wav')).message).toContain(
      'expected a "fmt " chunk',
    );
    expect(
      formatError(() => decodeWav(wav([chunk('fmt ', fmtBody(1, 1, 8000, 16))]), 'b.wav')).message,
    ).toContain('expected a "data" chunk');
    const mk = (tag: number, ch: number, rate: number, bits: number, align?: number) =>
      formatError(() =>
        decodeWav(
          wav([chunk('fmt ', fmtBody(tag, ch, rate, bits, align)), chunk('data', [0, 0, 0, 0])]),
          'f.wav',
        ),
      ).message;
    expect(mk(7, 1, 8000, 8)).toBe(
      'f.wav: chunk "fmt " at byte 12: expected PCM 8/16/24/32-bit or IEEE float 32/64-bit, found mu-law 8-bit',
    );
    expect(mk(0x11, 1, 8000, 4, 1)).toContain('found IMA ADPCM 4-bit');
    expect(mk(1, 1, 8000, 12, 2)).toContain('found PCM 12-bit');
    expect(mk(1, 0, 8000, 16, 2)).toContain('expected 1 to 64 channels, found 0');
    expect(mk(1, 1, 4000, 16)).toContain('found 4000 Hz');
    expect(mk(1, 1, 400000, 16)).toContain('found 400000 Hz');
    expect(mk(1, 2, 8000, 16, 3)).toContain('expected block align 4');
    expect(
      formatError(() =>
        decodeWav(wav([chunk('fmt ', fmtBody(1, 2, 8000, 16)), chunk('data', [0, 0])]), 'p.wav'),
      ).message,
    ).toContain('chunk "data" at byte 36: expected a whole number of 4-byte frames');
  });
  it('never crashes: corrupted and truncated files give a decode or a FormatError (both engines)', () => {
    const rng = new Rng('wav-fuzz');
    const base = encodeWav({
      sampleRate: 22050,
      channels: [Float32Array.from({ length: 64 }, (_, i) => Math.sin(i))],
    });
    for (let trial = 0; trial < 400; trial++) {
      const b = base.slice(0, trial < 100 ? trial : base.length);
      for (let k = 0; k < 1 + rng.int(4); k++)
        if (b.length) b[rng.int(Math.min(b.length, 48))] = rng.int(256);
      try {
        const a = decodeWav(b, 'fuzz.wav', { engine: trial % 2 ? 'wavefile' : 'native' });
        expect(a.channels.length).toBeGreaterThan(0);
      } catch (e) {
        expect(e).toBeInstanceOf(FormatError);
      }
    }
  });
});

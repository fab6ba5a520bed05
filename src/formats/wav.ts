/**
 * WAV in Node (the page decodes audio with the browser's decoder). The RIFF structure is always checked
 * here first (wavefile silently reads a truncated data chunk and throws untyped errors on malformed
 * files). Samples are then converted by a typed DataView loop (engine 'native', the default), or by
 * the `wavefile` package (engine 'wavefile'), which is only ever handed a canonical file (one 16-byte
 * `fmt ` chunk + the validated `data` chunk). The two engines give identical samples and bytes (tested);
 * the native one is 8 to 20 times faster (tests/bench/formats.bench.ts reports both on a 37 s episode),
 * which matters to the corpus generator writing some 260 episodes.
 *
 * Accepted: PCM 8/16/24/32-bit, IEEE float 32/64-bit (also inside WAVE_FORMAT_EXTENSIBLE), 1 to 64
 * channels, 8 kHz to 192 kHz. Integer samples map to [-1, 1) by dividing by 2^(bits-1) (8-bit is
 * unsigned with 128 as zero); encoding scales by the same factor, rounds and clips. The encoder writes
 * the canonical 44-byte header (format tag 1 or 3).
 */
import * as wavefileModule from 'wavefile';
import { FormatError } from '../core/errors.ts';
import type { AudioData } from '../core/types.ts';
import { checkDuration, MAX_WAV_BYTES } from './limits.ts';

// wavefile ships CommonJS for Node (namespace.default.WaveFile) and ESM for bundlers (namespace.WaveFile).
type WaveFileInstance = {
  fromScratch(
    channels: number,
    rate: number,
    bitDepth: string,
    samples: ArrayLike<number>[] | ArrayLike<number>,
  ): void;
  fromBuffer(bytes: Uint8Array): void;
  toBuffer(): Uint8Array;
  getSamples(interleaved: boolean, out: Float64ArrayConstructor): Float64Array | Float64Array[];
};
const wfns = wavefileModule as unknown as {
  WaveFile?: new () => WaveFileInstance;
  default?: { WaveFile: new () => WaveFileInstance };
};
const WaveFile = (wfns.WaveFile ?? wfns.default?.WaveFile) as new () => WaveFileInstance;

export const MIN_SAMPLE_RATE = 8000;
export const MAX_SAMPLE_RATE = 192000;
export const MAX_CHANNELS = 64;

const FORMAT_NAMES: Record<number, string> = {
  1: 'PCM',
  2: 'MS ADPCM',
  3: 'IEEE float',
  6: 'A-law',
  7: 'mu-law',
  17: 'IMA ADPCM',
  49: 'GSM 6.10',
  85: 'MPEG layer 3',
  65534: 'extensible',
};

export interface WavInfo {
  /** 1 = PCM, 3 = IEEE float (after resolving WAVE_FORMAT_EXTENSIBLE). */
  format: 1 | 3;
  channels: number;
  sampleRate: number;
  bitsPerSample: number;
  /** Byte offset and length of the sample data. */
  dataOffset: number;
  dataLength: number;
  frames: number;
}

function fourcc(b: Uint8Array, at: number): string {
  let s = '';
  for (let i = 0; i < 4; i++) {
    const c = b[at + i];
    s += c >= 32 && c < 127 ? String.fromCharCode(c) : `\\x${c.toString(16).padStart(2, '0')}`;
  }
  return s;
}

/** Walk the RIFF chunks and validate the format; throws FormatError naming the byte offset or chunk. */
export function inspectWav(bytes: Uint8Array, file: string, fileLength?: number): WavInfo {
  // `bytes` may be only the head of the file (fileLength long): the chunks up to "data" must be in it.
  const len = fileLength ?? bytes.length;
  const inHead = (end: number, pos: number) => {
    if (end > bytes.length)
      throw new FormatError(
        file,
        `byte ${pos}`,
        `the "fmt " and "data" chunk headers within the first ${bytes.length} bytes`,
        'more chunks before them',
      );
  };
  if (len === 0) throw new FormatError(file, 'byte 0', 'a RIFF/WAVE file', 'an empty file');
  if (len < 12) throw new FormatError(file, 'byte 0', 'a 12-byte RIFF/WAVE header', `${len} bytes`);
  if (len > MAX_WAV_BYTES)
    throw new FormatError(
      file,
      'byte 0',
      `a file of at most ${MAX_WAV_BYTES} bytes (input limit)`,
      `${len} bytes`,
    );
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const riff = fourcc(bytes, 0);
  if (riff !== 'RIFF') {
    const what = riff === 'RIFX' || riff === 'RF64' ? `a ${riff} file (not supported)` : `"${riff}"`;
    throw new FormatError(file, 'byte 0', '"RIFF"', what);
  }
  const wave = fourcc(bytes, 8);
  if (wave !== 'WAVE') throw new FormatError(file, 'byte 8', 'form type "WAVE"', `"${wave}"`);
  let fmt: {
    at: number;
    tag: number;
    channels: number;
    rate: number;
    blockAlign: number;
    bits: number;
  } | null = null;
  let data: { at: number; offset: number; length: number } | null = null;
  let pos = 12;
  while (pos + 8 <= len) {
    inHead(pos + 8, pos);
    const id = fourcc(bytes, pos);
    const size = dv.getUint32(pos + 4, true);
    const body = pos + 8;
    if (id === 'fmt ') {
      if (size < 16) throw new FormatError(file, `chunk "fmt " at byte ${pos}`, 'a size >= 16', String(size));
      if (body + size > len) {
        throw new FormatError(
          file,
          `chunk "fmt " at byte ${pos}`,
          `${size} bytes of format`,
          `${len - body} bytes left`,
        );
      }
      inHead(body + Math.min(size, 40), pos);
      let tag = dv.getUint16(body, true);
      if (tag === 0xfffe) {
        if (size < 40) {
          throw new FormatError(
            file,
            `chunk "fmt " at byte ${pos}`,
            'a 40-byte WAVE_FORMAT_EXTENSIBLE format',
            `${size}`,
          );
        }
        tag = dv.getUint16(body + 24, true); // first two bytes of the SubFormat GUID
      }
      fmt = {
        at: pos,
        tag,
        channels: dv.getUint16(body + 2, true),
        rate: dv.getUint32(body + 4, true),
        blockAlign: dv.getUint16(body + 12, true),
        bits: dv.getUint16(body + 14, true),
      };
    } else if (id === 'data') {
      if (body + size > len) {
        throw new FormatError(
          file,
          `chunk "data" at byte ${pos}`,
          `${size} bytes of samples (file truncated?)`,
          `${len - body} bytes left`,
        );
      }
      data = { at: pos, offset: body, length: size };
      break;
    } else if (body + size > len) {
      throw new FormatError(
        file,
        `chunk "${id}" at byte ${pos}`,
        `${size} bytes of chunk data`,
        `${len - body} bytes left`,
      );
    }
    pos = body + size + (size & 1); // chunks are padded to even length
  }
  if (!fmt) throw new FormatError(file, `byte ${pos}`, 'a "fmt " chunk before the "data" chunk', 'none');
  if (!data) throw new FormatError(file, `byte ${pos}`, 'a "data" chunk', 'end of file');
  const where = `chunk "fmt " at byte ${fmt.at}`;
  const okFormat =
    (fmt.tag === 1 && [8, 16, 24, 32].includes(fmt.bits)) || (fmt.tag === 3 && [32, 64].includes(fmt.bits));
  if (!okFormat) {
    const name = FORMAT_NAMES[fmt.tag] ?? `format tag 0x${fmt.tag.toString(16)}`;
    throw new FormatError(
      file,
      where,
      'PCM 8/16/24/32-bit or IEEE float 32/64-bit',
      `${name} ${fmt.bits}-bit`,
    );
  }
  if (fmt.channels < 1 || fmt.channels > MAX_CHANNELS) {
    throw new FormatError(file, where, `1 to ${MAX_CHANNELS} channels`, String(fmt.channels));
  }
  if (fmt.rate < MIN_SAMPLE_RATE || fmt.rate > MAX_SAMPLE_RATE) {
    throw new FormatError(
      file,
      where,
      `a sample rate of ${MIN_SAMPLE_RATE} to ${MAX_SAMPLE_RATE} Hz`,
      `${fmt.rate} Hz`,
    );
  }
  const frameBytes = (fmt.channels * fmt.bits) / 8;
  if (fmt.blockAlign !== frameBytes) {
    throw new FormatError(
      file,
      where,
      `block align ${frameBytes} (channels x bytes per sample)`,
      String(fmt.blockAlign),
    );
  }
  if (data.length % frameBytes !== 0) {
    throw new FormatError(
      file,
      `chunk "data" at byte ${data.at}`,
      `a whole number of ${frameBytes}-byte frames`,
      `${data.length} bytes`,
    );
  }
  checkDuration(data.length / frameBytes / fmt.rate, file, `chunk "data" at byte ${data.at}`);
  return {
    format: fmt.tag as 1 | 3,
    channels: fmt.channels,
    sampleRate: fmt.rate,
    bitsPerSample: fmt.bits,
    dataOffset: data.offset,
    dataLength: data.length,
    frames: data.length / frameBytes,
  };
}

/** A minimal WAV (RIFF + 16-byte fmt + data) holding the validated samples, for wavefile. */
function canonical(bytes: Uint8Array, info: WavInfo): Uint8Array {
  const out = new Uint8Array(44 + info.dataLength);
  const dv = new DataView(out.buffer);
  out.set([0x52, 0x49, 0x46, 0x46], 0);
  dv.setUint32(4, 36 + info.dataLength, true);
  out.set([0x57, 0x41, 0x56, 0x45, 0x66, 0x6d, 0x74, 0x20], 8);
  dv.setUint32(16, 16, true);
  dv.setUint16(20, info.format, true);
  dv.setUint16(22, info.channels, true);
  dv.setUint32(24, info.sampleRate, true);
  const blockAlign = (info.channels * info.bitsPerSample) / 8;
  dv.setUint32(28, info.sampleRate * blockAlign, true);
  dv.setUint16(32, blockAlign, true);
  dv.setUint16(34, info.bitsPerSample, true);
  out.set([0x64, 0x61, 0x74, 0x61], 36);
  dv.setUint32(40, info.dataLength, true);
  out.set(bytes.subarray(info.dataOffset, info.dataOffset + info.dataLength), 44);
  return out;
}

export type WavEngine = 'native' | 'wavefile';

/** Integer or float sample reader at a byte offset (little-endian). */
export function sampleReader(dv: DataView, info: WavInfo): (at: number) => number {
  const bits = info.bitsPerSample;
  if (info.format === 3)
    return bits === 32 ? (at) => dv.getFloat32(at, true) : (at) => dv.getFloat64(at, true);
  if (bits === 8) return (at) => (dv.getUint8(at) - 128) / 128;
  if (bits === 16) return (at) => dv.getInt16(at, true) / 32768;
  if (bits === 24) {
    return (at) =>
      ((dv.getUint8(at) | (dv.getUint8(at + 1) << 8) | (dv.getInt8(at + 2) << 16)) as number) / 8388608;
  }
  return (at) => dv.getInt32(at, true) / 2147483648;
}

function decodeNative(bytes: Uint8Array, info: WavInfo): Float32Array[] {
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const read = sampleReader(dv, info);
  const bps = info.bitsPerSample / 8;
  const frameBytes = bps * info.channels;
  const channels: Float32Array[] = [];
  for (let c = 0; c < info.channels; c++) {
    const ch = new Float32Array(info.frames);
    let at = info.dataOffset + c * bps;
    for (let i = 0; i < info.frames; i++, at += frameBytes) ch[i] = read(at);
    channels.push(ch);
  }
  return channels;
}

function decodeWithWavefile(bytes: Uint8Array, info: WavInfo, file: string): Float32Array[] {
  let raw: Float64Array | Float64Array[];
  try {
    const wf = new WaveFile();
    wf.fromBuffer(canonical(bytes, info));
    raw = wf.getSamples(false, Float64Array);
  } catch (e) {
    throw new FormatError(
      file,
      `chunk "data" at byte ${info.dataOffset - 8}`,
      'decodable samples',
      String(e),
    );
  }
  const perChannel = Array.isArray(raw) ? raw : [raw];
  const bits = info.bitsPerSample;
  const scale = info.format === 3 ? 1 : 1 / 2 ** (bits - 1);
  const zero = info.format === 1 && bits === 8 ? 128 : 0;
  return perChannel.map((src) => {
    const ch = new Float32Array(src.length);
    for (let i = 0; i < src.length; i++) ch[i] = (src[i] - zero) * scale;
    return ch;
  });
}

export interface DecodeWavOptions {
  engine?: WavEngine;
  /** Receives remarks on samples that decode but look wrong (audioWarnings); the samples are kept as is. */
  onWarning?: (message: string) => void;
}

/**
 * Decode a WAV file to float channels (integer formats land in [-1, 1); float files are returned as
 * stored). Any malformed or unsupported input is a FormatError.
 */
export function decodeWav(bytes: Uint8Array, file: string, options: DecodeWavOptions = {}): AudioData {
  const info = inspectWav(bytes, file);
  if (info.frames === 0) {
    return {
      sampleRate: info.sampleRate,
      channels: Array.from({ length: info.channels }, () => new Float32Array(0)),
    };
  }
  const channels =
    options.engine === 'wavefile' ? decodeWithWavefile(bytes, info, file) : decodeNative(bytes, info);
  const audio = { sampleRate: info.sampleRate, channels };
  if (options.onWarning) for (const w of audioWarnings(audio, file)) options.onWarning(w);
  return audio;
}

/** A mix this far below the mean channel power (-30 dB) means the channels cancel. */
const CANCEL_RATIO = 1e-3;
/** Below this mean-square power (-80 dBFS) a recording is taken as silence, not as cancelling. */
const SILENCE_POWER = 1e-8;

/**
 * Remarks (not errors) on audio that decodes but would mislead the analysis: float samples outside
 * [-1, 1] (the analysis reads them unscaled) and channels that cancel when averaged to mono (e.g. one
 * channel inverted: the mix is near silence, so no frame is voiced).
 */
export function audioWarnings(audio: AudioData, file: string): string[] {
  const scan = new AudioWarningScan(audio.channels.length, audio.sampleRate, file);
  scan.add(audio.channels);
  return scan.messages();
}

/** audioWarnings over a sound read in blocks (consecutive, every channel each time); same messages. */
export class AudioWarningScan {
  private readonly over: number[];
  private readonly peak: number[];
  private readonly first: number[];
  private n = 0;
  private chPower = 0;
  private mixPower = 0;

  constructor(
    readonly channels: number,
    readonly sampleRate: number,
    readonly file: string,
  ) {
    this.over = new Array<number>(channels).fill(0);
    this.peak = new Array<number>(channels).fill(0);
    this.first = new Array<number>(channels).fill(-1);
  }

  add(block: readonly ArrayLike<number>[]): void {
    const len = block[0]?.length ?? 0;
    block.forEach((ch, c) => {
      for (let i = 0; i < len; i++) {
        const a = Math.abs(ch[i]);
        if (a > 1) {
          if (this.first[c] < 0) this.first[c] = this.n + i;
          this.over[c]++;
          if (a > this.peak[c]) this.peak[c] = a;
        }
      }
    });
    if (block.length > 1) {
      let chPower = this.chPower;
      let mixPower = this.mixPower;
      const inv = 1 / block.length;
      for (let i = 0; i < len; i++) {
        let m = 0;
        for (const ch of block) {
          m += ch[i];
          chPower += ch[i] * ch[i];
        }
        m *= inv;
        mixPower += m * m;
      }
      this.chPower = chPower;
      this.mixPower = mixPower;
    }
    this.n += len;
  }

  messages(): string[] {
    const out: string[] = [];
    const { file, n } = this;
    for (let c = 0; c < this.channels; c++)
      if (this.over[c] > 0)
        out.push(
          `${file}: channel ${c + 1}: ${this.over[c]} sample(s) outside [-1, 1] (peak ${this.peak[c].toPrecision(4)}, first at ${(this.first[c] / this.sampleRate).toFixed(3)} s); read as they are, not clipped`,
        );
    if (this.channels > 1 && n > 0) {
      const chPower = this.chPower / (n * this.channels);
      const mixPower = this.mixPower / n;
      if (chPower > SILENCE_POWER && mixPower < CANCEL_RATIO * chPower)
        out.push(
          `${file}: the ${this.channels} channels cancel when mixed to mono (mix ${(10 * Math.log10(mixPower / chPower || 1e-30)).toFixed(1)} dB below the channels); is one channel inverted?`,
        );
    }
    return out;
  }
}

export type WavBitDepth = 8 | 16 | 24 | 32 | '32f' | '64f';

/** Integer code of a float sample at `full` = 2^(bits-1): scaled, rounded, clipped; NaN -> 0. */
function quantize(x: number, full: number): number {
  const v = Math.round(x * full);
  return v > full - 1 ? full - 1 : v < -full ? -full : Number.isNaN(v) ? 0 : v;
}

function encodeNative(audio: AudioData, depth: WavBitDepth): Uint8Array {
  const nch = audio.channels.length;
  const n = audio.channels[0].length;
  const isFloat = depth === '32f' || depth === '64f';
  const bits = depth === '32f' ? 32 : depth === '64f' ? 64 : depth;
  const bps = bits / 8;
  const dataLength = n * nch * bps;
  const pad = dataLength & 1;
  const out = new Uint8Array(44 + dataLength + pad);
  const dv = new DataView(out.buffer);
  out.set([0x52, 0x49, 0x46, 0x46], 0);
  dv.setUint32(4, 36 + dataLength + pad, true);
  out.set([0x57, 0x41, 0x56, 0x45, 0x66, 0x6d, 0x74, 0x20], 8);
  dv.setUint32(16, 16, true);
  dv.setUint16(20, isFloat ? 3 : 1, true);
  dv.setUint16(22, nch, true);
  dv.setUint32(24, audio.sampleRate, true);
  dv.setUint32(28, audio.sampleRate * nch * bps, true);
  dv.setUint16(32, nch * bps, true);
  dv.setUint16(34, bits, true);
  out.set([0x64, 0x61, 0x74, 0x61], 36);
  dv.setUint32(40, dataLength, true);
  const full = 2 ** (bits - 1);
  for (let c = 0; c < nch; c++) {
    const src = audio.channels[c];
    let at = 44 + c * bps;
    const step = nch * bps;
    if (depth === '32f') for (let i = 0; i < n; i++, at += step) dv.setFloat32(at, src[i], true);
    else if (depth === '64f') for (let i = 0; i < n; i++, at += step) dv.setFloat64(at, src[i], true);
    else if (bits === 8)
      for (let i = 0; i < n; i++, at += step) dv.setUint8(at, quantize(src[i], full) + 128);
    else if (bits === 16)
      for (let i = 0; i < n; i++, at += step) dv.setInt16(at, quantize(src[i], full), true);
    else if (bits === 24) {
      for (let i = 0; i < n; i++, at += step) {
        const v = quantize(src[i], full);
        dv.setUint8(at, v & 255);
        dv.setUint8(at + 1, (v >> 8) & 255);
        dv.setUint8(at + 2, (v >> 16) & 255);
      }
    } else for (let i = 0; i < n; i++, at += step) dv.setInt32(at, quantize(src[i], full), true);
  }
  return out;
}

function encodeWithWavefile(audio: AudioData, depth: WavBitDepth): Uint8Array {
  const nch = audio.channels.length;
  const n = audio.channels[0].length;
  let code: string;
  let samples: Float64Array[];
  if (depth === '32f' || depth === '64f') {
    code = depth === '32f' ? '32f' : '64';
    samples = audio.channels.map((c) => Float64Array.from(c));
  } else {
    code = String(depth);
    const full = 2 ** (depth - 1);
    const zero = depth === 8 ? 128 : 0;
    samples = audio.channels.map((c) => {
      const out = new Float64Array(n);
      for (let i = 0; i < n; i++) out[i] = quantize(c[i], full) + zero;
      return out;
    });
  }
  const wf = new WaveFile();
  wf.fromScratch(nch, audio.sampleRate, code, nch === 1 ? samples[0] : samples);
  return wf.toBuffer();
}

/** Encode audio as WAV (PCM 16-bit by default). Samples outside [-1, 1] are clipped for integer depths. */
export function encodeWav(
  audio: AudioData,
  options: { bitDepth?: WavBitDepth; engine?: WavEngine } = {},
): Uint8Array {
  const depth = options.bitDepth ?? 16;
  const nch = audio.channels.length;
  if (nch < 1 || nch > MAX_CHANNELS) throw new RangeError(`encodeWav: ${nch} channels (1..${MAX_CHANNELS})`);
  const rate = audio.sampleRate;
  if (!Number.isInteger(rate) || rate < 1) throw new RangeError(`encodeWav: sample rate ${rate}`);
  const n = audio.channels[0].length;
  if (audio.channels.some((c) => c.length !== n))
    throw new RangeError('encodeWav: channels differ in length');
  if (![8, 16, 24, 32, '32f', '64f'].includes(depth)) throw new RangeError(`encodeWav: bit depth ${depth}`);
  return options.engine === 'wavefile' ? encodeWithWavefile(audio, depth) : encodeNative(audio, depth);
}

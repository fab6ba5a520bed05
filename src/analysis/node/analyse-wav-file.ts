/**
 * Node only (fs): the offline analysis of a WAV file read from disk in blocks (block-analysis.ts), so a
 * long recording is never held whole: neither the file's bytes nor its decoded channels. Three passes
 * over the file: samples checked (finite), warnings scanned (wav.ts audioWarnings) and the mean summed;
 * then the global peak; then the frames. The result equals analyseAudio(decodeWav(file)) bit for bit
 * (tests/analysis/block-analysis.test.ts). With `keepMono`, the mixed signal is kept for later steps (the
 * transcription reads it), 8 bytes per sample.
 */
import { closeSync, existsSync, fstatSync, openSync, readSync, statSync } from 'node:fs';
import { FormatError } from '../../core/errors.ts';
import { AudioWarningScan, inspectWav, sampleReader, type WavInfo } from '../../formats/wav.ts';
import { BlockAnalysis, GlobalPeakScan } from '../block-analysis.ts';
import type { AudioAnalysis, FeatureOptions } from '../features.ts';

/** How much of the file is read for the chunks before the samples. */
const HEAD_BYTES = 1 << 20;
/** Samples per channel decoded at a time. */
const BLOCK_FRAMES = 1 << 16;

export interface WavFileAnalysis<M extends Float64Array | null> {
  analysis: Omit<AudioAnalysis, 'mono'> & { mono: M };
  channels: number;
}

/**
 * The WAV's format when it can be analysed in blocks: a RIFF file whose format and data chunk headers
 * lie in its first megabyte; null otherwise (the caller reads it whole). Other damage is a FormatError.
 */
export function wavBlockInfo(path: string): WavInfo | null {
  // A missing or special file is left to the whole-file reader, which names the problem.
  if (!existsSync(path) || !statSync(path).isFile()) return null;
  const fd = openSync(path, 'r');
  try {
    const size = fstatSync(fd).size;
    const head = Buffer.alloc(Math.min(size, HEAD_BYTES));
    readSync(fd, head, 0, head.length, 0);
    const u8 = new Uint8Array(head.buffer, head.byteOffset, head.length);
    if (head.length < 12 || head.toString('latin1', 0, 4) !== 'RIFF') return null;
    try {
      return inspectWav(u8, path, size);
    } catch (e) {
      if (e instanceof FormatError && /within the first \d+ bytes/.test(e.message)) return null;
      throw e;
    }
  } finally {
    closeSync(fd);
  }
}

/** Calls `each` with consecutive blocks of the mixed mono signal (mixToMono64's arithmetic) and channels. */
function readBlocks(
  path: string,
  info: WavInfo,
  each: (mono: Float64Array, channels: Float32Array[], first: number) => void,
): void {
  const fd = openSync(path, 'r');
  try {
    const bps = info.bitsPerSample / 8;
    const frameBytes = bps * info.channels;
    const raw = Buffer.alloc(BLOCK_FRAMES * frameBytes);
    const dv = new DataView(raw.buffer, raw.byteOffset, raw.length);
    const read = sampleReader(dv, info);
    const channels = Array.from({ length: info.channels }, () => new Float32Array(BLOCK_FRAMES));
    const mono = new Float64Array(BLOCK_FRAMES);
    const inv = 1 / info.channels;
    for (let first = 0; first < info.frames; first += BLOCK_FRAMES) {
      const n = Math.min(BLOCK_FRAMES, info.frames - first);
      const bytes = n * frameBytes;
      let got = 0;
      while (got < bytes) {
        const r = readSync(fd, raw, got, bytes - got, info.dataOffset + first * frameBytes + got);
        if (r <= 0)
          throw new FormatError(
            path,
            `byte ${info.dataOffset + first * frameBytes + got}`,
            'more samples',
            'end of file',
          );
        got += r;
      }
      for (let c = 0; c < info.channels; c++) {
        const ch = channels[c];
        // Through Float32, as decodeWav stores them.
        for (let i = 0, at = c * bps; i < n; i++, at += frameBytes) ch[i] = read(at);
      }
      if (info.channels === 1) for (let i = 0; i < n; i++) mono[i] = channels[0][i];
      else {
        mono.fill(0, 0, n);
        for (const ch of channels) for (let i = 0; i < n; i++) mono[i] += ch[i];
        for (let i = 0; i < n; i++) mono[i] *= inv;
      }
      each(
        mono.subarray(0, n),
        channels.map((ch) => ch.subarray(0, n)),
        first,
      );
    }
  } finally {
    closeSync(fd);
  }
}

/**
 * Analyses the WAV at `path` (wavBlockInfo must have accepted it) in blocks. Warnings on the samples go
 * to `onWarning`; a non-finite sample is a FormatError naming the first one (as validateAudio does).
 */
export function analyseWavFile<K extends boolean>(
  path: string,
  info: WavInfo,
  options: FeatureOptions & { keepMono: K; onWarning?: (message: string) => void },
): WavFileAnalysis<K extends true ? Float64Array : null> {
  const { keepMono, onWarning, ...featureOptions } = options;
  const source = featureOptions.source ?? path;
  const n = info.frames;
  const fs = info.sampleRate;
  const warnings = new AudioWarningScan(info.channels, fs, path);
  const peak = new GlobalPeakScan(n);
  const firstBad: { at: number; value: number }[] = Array.from({ length: info.channels }, () => ({
    at: -1,
    value: 0,
  }));
  const mono = keepMono ? new Float64Array(n) : null;
  readBlocks(path, info, (x, channels, first) => {
    channels.forEach((ch, c) => {
      if (firstBad[c].at >= 0) return;
      for (let i = 0; i < ch.length; i++)
        if (!Number.isFinite(ch[i])) {
          firstBad[c] = { at: first + i, value: ch[i] };
          break;
        }
    });
    warnings.add(channels);
    peak.addToMean(x);
    mono?.set(x, first);
  });
  const bad = firstBad.findIndex((b) => b.at >= 0);
  if (bad >= 0)
    throw new FormatError(
      source,
      `channel ${bad}, sample ${firstBad[bad].at} (t = ${(firstBad[bad].at / fs).toFixed(6)} s)`,
      'a finite sample value',
      String(firstBad[bad].value),
    );
  if (onWarning) for (const w of warnings.messages()) onWarning(w);
  if (mono) peak.addToPeak(mono);
  else readBlocks(path, info, (x) => peak.addToPeak(x));
  const analysis = new BlockAnalysis(fs, n, peak.peak, featureOptions);
  if (mono)
    for (let i = 0; i < n; i += BLOCK_FRAMES) analysis.push(mono.subarray(i, Math.min(n, i + BLOCK_FRAMES)));
  else readBlocks(path, info, (x) => analysis.push(x));
  return {
    analysis: analysis.finish(mono) as WavFileAnalysis<K extends true ? Float64Array : null>['analysis'],
    channels: info.channels,
  };
}

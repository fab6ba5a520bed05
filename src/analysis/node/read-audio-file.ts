/**
 * Node only (child_process, fs): reads an audio file into AudioData for the CLI, training and tests.
 * WAV is decoded in-process (src/formats/wav.ts); anything else (Ogg, MP3, FLAC...) is converted to a
 * 32-bit float WAV in a temporary folder by sox, or by ffmpeg when sox cannot read it, then decoded.
 * Errors are FormatErrors that name the file.
 */
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { FormatError } from '../../core/errors.ts';
import type { AudioData } from '../../core/types.ts';
import { decodeWav } from '../../formats/wav.ts';

function hasTool(tool: string): boolean {
  try {
    execFileSync(tool, [tool === 'sox' ? '--version' : '-version'], { stdio: 'ignore' });
    return true;
  } catch {
    return false;
  }
}

function isRiffWave(bytes: Uint8Array): boolean {
  const tag = (o: number) => String.fromCharCode(...bytes.subarray(o, o + 4));
  return bytes.length >= 12 && (tag(0) === 'RIFF' || tag(0) === 'RF64') && tag(8) === 'WAVE';
}

/**
 * `onWarning` receives remarks on audio that decodes but looks wrong (float samples beyond [-1, 1],
 * channels that cancel when mixed: wav.ts audioWarnings); the samples are kept as they are.
 */
export function readAudioFile(path: string, onWarning?: (message: string) => void): AudioData {
  if (!existsSync(path)) throw new FormatError(path, 'file', 'an existing audio file', 'no such file');
  if (!statSync(path).isFile())
    throw new FormatError(path, 'file', 'a regular file', 'a directory or device');
  const bytes = new Uint8Array(readFileSync(path));
  if (bytes.length === 0) throw new FormatError(path, 'byte 0', 'audio data', 'an empty file');
  if (isRiffWave(bytes)) return decodeWav(bytes, path, { onWarning });
  const tools = ['sox', 'ffmpeg'].filter(hasTool);
  const head = Array.from(bytes.subarray(0, 8), (b) => b.toString(16).padStart(2, '0')).join(' ');
  if (tools.length === 0)
    throw new FormatError(
      path,
      'byte 0',
      'a WAV file (other formats need sox or ffmpeg on the PATH, and neither is installed: apt-get install -y sox)',
      `bytes ${head}`,
    );
  const dir = mkdtempSync(join(tmpdir(), 'laughmotion-decode-'));
  const out = join(dir, 'decoded.wav');
  const failures: string[] = [];
  try {
    for (const tool of tools) {
      const args =
        tool === 'sox'
          ? [path, '-e', 'floating-point', '-b', '32', out]
          : ['-v', 'error', '-nostdin', '-y', '-i', path, '-vn', '-c:a', 'pcm_f32le', out];
      try {
        execFileSync(tool, args, { stdio: ['ignore', 'ignore', 'pipe'], timeout: 120_000 });
        if (existsSync(out) && statSync(out).size > 44)
          return decodeWav(new Uint8Array(readFileSync(out)), path, { onWarning });
        failures.push(`${tool}: no audio decoded`);
      } catch (e) {
        if (e instanceof FormatError) throw e;
        const err = e as { stderr?: Buffer; message: string };
        failures.push(`${tool}: ${(err.stderr?.toString() || err.message).trim().split('\n')[0]}`);
      }
    }
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
  throw new FormatError(
    path,
    'byte 0',
    'audio that WAV, sox or ffmpeg can decode',
    `bytes ${head} (${failures.join('; ')})`,
  );
}

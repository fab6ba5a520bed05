/**
 * Node-only: per-episode cache of extractFeatures results in data/cache/features/<hash of src/analysis>/,
 * so retraining and benchmarks do not re-run the pitch analysis. A cached file is used only when the
 * audio checksum matches and the extractor code is the same (its hash names the folder).
 */
import { createHash } from 'node:crypto';
import { existsSync, mkdirSync, readdirSync, readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import type { AudioFeatures, Episode } from '../../core/types.ts';

export function analysisKey(): string {
  const dir = path.join(import.meta.dirname, '../../analysis');
  const h = createHash('sha1');
  for (const f of readdirSync(dir)
    .filter((x) => x.endsWith('.ts'))
    .sort())
    h.update(f).update(readFileSync(path.join(dir, f)));
  return h.digest('hex').slice(0, 12);
}

export function audioChecksum(ep: Episode): string {
  const h = createHash('sha1');
  h.update(String(ep.audio.sampleRate));
  for (const ch of ep.audio.channels) h.update(new Uint8Array(ch.buffer, ch.byteOffset, ch.byteLength));
  return h.digest('hex');
}

export class FeatureCache {
  readonly dir: string;
  constructor(root = 'data/cache/features') {
    this.dir = path.join(root, analysisKey());
  }

  private file(ep: Episode): string {
    return path.join(this.dir, ep.subject, `${ep.id}.json`);
  }

  get(ep: Episode, checksum = audioChecksum(ep)): AudioFeatures | null {
    const file = this.file(ep);
    if (!existsSync(file)) return null;
    try {
      const c = JSON.parse(readFileSync(file, 'utf8'));
      if (c.checksum !== checksum) return null;
      return { fps: c.fps, pitchHz: Float64Array.from(c.pitchHz), energyDb: Float64Array.from(c.energyDb) };
    } catch {
      return null;
    }
  }

  set(ep: Episode, f: AudioFeatures, checksum = audioChecksum(ep)): void {
    const file = this.file(ep);
    mkdirSync(path.dirname(file), { recursive: true });
    writeFileSync(
      file,
      JSON.stringify({
        checksum,
        fps: f.fps,
        pitchHz: Array.from(f.pitchHz),
        energyDb: Array.from(f.energyDb),
      }),
    );
  }
}

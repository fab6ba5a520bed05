/**
 * Node-only: per-episode cache of extractFeatures results in data/cache/features/<hash of src/analysis>/,
 * so retraining and benchmarks do not re-run the pitch analysis. Files are named by the audio's checksum
 * (content-addressed), so corpora whose episodes share names (another simulator style, another seed)
 * never evict each other's entries, and the extractor code's hash names the folder.
 */
import { createHash } from 'node:crypto';
import { existsSync, mkdirSync, readdirSync, readFileSync, renameSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { extractFeatures } from '../../analysis/features.ts';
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

  private file(checksum: string): string {
    return path.join(this.dir, checksum.slice(0, 2), `${checksum}.json`);
  }

  get(ep: Episode, checksum = audioChecksum(ep)): AudioFeatures | null {
    const file = this.file(checksum);
    if (!existsSync(file)) return null;
    try {
      const c = JSON.parse(readFileSync(file, 'utf8'));
      if (c.checksum !== checksum) return null;
      return { fps: c.fps, pitchHz: Float64Array.from(c.pitchHz), energyDb: Float64Array.from(c.energyDb) };
    } catch {
      return null;
    }
  }

  /** The episode's features from the cache, else extracted (at the motion's fps) and stored. */
  features(ep: Episode): AudioFeatures {
    const checksum = audioChecksum(ep);
    const hit = this.get(ep, checksum);
    if (hit) return hit;
    const f = extractFeatures(ep.audio, { fps: ep.motion.fps });
    this.set(ep, f, checksum);
    return f;
  }

  set(ep: Episode, f: AudioFeatures, checksum = audioChecksum(ep)): void {
    const file = this.file(checksum);
    mkdirSync(path.dirname(file), { recursive: true });
    // Written aside and renamed: training workers may store the same episode at once.
    const part = `${file}.${process.pid}.part`;
    writeFileSync(
      part,
      JSON.stringify({
        checksum,
        fps: f.fps,
        pitchHz: Array.from(f.pitchHz),
        energyDb: Array.from(f.energyDb),
      }),
    );
    renameSync(part, file);
  }
}

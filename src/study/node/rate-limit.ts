/**
 * Fixed-window request counting in memory (per IP and per participant token). Nothing of it is
 * stored: the keys live only in this map, and windows older than their length are pruned.
 */
export interface Limit {
  max: number;
  windowMs: number;
}

export class RateLimiter {
  private windows = new Map<string, { start: number; count: number; windowMs: number }>();

  /** The seconds to wait before one more request under `key` is allowed, or null; counts nothing. */
  wait(key: string, limit: Limit, now: number): number | null {
    const w = this.windows.get(key);
    if (!w || now - w.start >= limit.windowMs)
      return limit.max >= 1 ? null : Math.ceil(limit.windowMs / 1000);
    if (w.count < limit.max) return null;
    return Math.max(1, Math.ceil((w.start + limit.windowMs - now) / 1000));
  }

  /** Counts one request under `key`; returns null when allowed, else the seconds to wait. */
  hit(key: string, limit: Limit, now: number): number | null {
    if (this.windows.size > 50_000) this.prune(now);
    const w = this.windows.get(key);
    if (!w || now - w.start >= limit.windowMs) {
      this.windows.set(key, { start: now, count: 1, windowMs: limit.windowMs });
      return limit.max >= 1 ? null : Math.ceil(limit.windowMs / 1000);
    }
    w.count++;
    if (w.count <= limit.max) return null;
    return Math.max(1, Math.ceil((w.start + limit.windowMs - now) / 1000));
  }

  private prune(now: number): void {
    for (const [k, w] of this.windows) if (now - w.start >= w.windowMs) this.windows.delete(k);
  }
}

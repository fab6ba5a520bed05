/**
 * Adaptive render quality. On a machine without GPU acceleration (software GL, e.g. SwiftShader)
 * a full-resolution frame with shadows can take 80 ms or more, and the laugh plays at a few frames
 * per second. The governor watches the interval between rendered frames while the picture moves
 * and steps down the pixel ratio (and then the shadows) when the median is slow, and back up when
 * it is fast again, at most one step per cooldown; a level that proved too slow is retried only
 * after a wait that doubles each time, so it does not oscillate.
 */
export interface QualityLevel {
  pixelRatio: number;
  shadows: boolean;
}

export interface GovernorOptions {
  /** Median frame interval (ms) above which quality steps down (default 45: under ~22 fps). */
  slowMs?: number;
  /** Median frame interval (ms) below which quality steps back up (default 20). */
  fastMs?: number;
  /** The median is over the frames of the last `windowMs` (default 1500) ... */
  windowMs?: number;
  /** ... and at least this many frames (default 8). */
  minFrames?: number;
  /** Minimum time between two changes (ms, default 2000). */
  cooldownMs?: number;
  /** Intervals longer than this are pauses, not slow frames (ms, default 250). */
  pauseMs?: number;
}

/** Levels from best to cheapest for a device pixel ratio. */
export function qualityLevels(devicePixelRatio: number): QualityLevel[] {
  const top = Math.min(2, Math.max(1, devicePixelRatio));
  const ratios = [top, 1, 0.75, 0.5].filter((r, i, a) => r <= top && a.indexOf(r) === i);
  return [
    ...ratios.map((pixelRatio) => ({ pixelRatio, shadows: true })),
    { pixelRatio: ratios[ratios.length - 1], shadows: false },
  ];
}

export class QualityGovernor {
  level = 0;
  private readonly slowMs: number;
  private readonly fastMs: number;
  private readonly windowMs: number;
  private readonly minFrames: number;
  private readonly cooldownMs: number;
  private readonly pauseMs: number;
  private intervals: number[] = [];
  private stamps: number[] = [];
  private lastFrame = Number.NaN;
  private lastChange = Number.NEGATIVE_INFINITY;
  /** A level found too slow is not tried again before this time; the wait doubles each time. */
  private retryAt: number[];
  private retryWait: number[];

  constructor(
    readonly levels: QualityLevel[],
    options: GovernorOptions = {},
  ) {
    if (levels.length === 0) throw new RangeError('QualityGovernor needs at least one level');
    this.slowMs = options.slowMs ?? 45;
    this.fastMs = options.fastMs ?? 20;
    this.windowMs = options.windowMs ?? 1500;
    this.minFrames = options.minFrames ?? 8;
    this.cooldownMs = options.cooldownMs ?? 2000;
    this.pauseMs = options.pauseMs ?? 250;
    this.retryAt = levels.map(() => Number.NEGATIVE_INFINITY);
    this.retryWait = levels.map(() => 10_000);
  }

  get current(): QualityLevel {
    return this.levels[this.level];
  }

  /**
   * Call once per rendered frame with its time (ms). Returns the new level when it changes, else
   * null. A still picture that is not redrawn sends no frames, so it never counts as slow.
   */
  frame(nowMs: number): QualityLevel | null {
    const dt = nowMs - this.lastFrame;
    this.lastFrame = nowMs;
    if (!(dt > 0) || dt > this.pauseMs) return null;
    this.intervals.push(dt);
    this.stamps.push(nowMs);
    while (this.stamps.length > this.minFrames && nowMs - this.stamps[0] > this.windowMs) {
      this.stamps.shift();
      this.intervals.shift();
    }
    const spanned = nowMs - this.stamps[0] + this.intervals[0] >= this.windowMs;
    if (this.intervals.length < this.minFrames || !spanned || nowMs - this.lastChange < this.cooldownMs)
      return null;
    const sorted = [...this.intervals].sort((a, b) => a - b);
    const median = sorted[Math.floor(sorted.length / 2)];
    let next = this.level;
    if (median > this.slowMs && this.level < this.levels.length - 1) {
      next++;
      this.retryAt[this.level] = nowMs + this.retryWait[this.level];
      this.retryWait[this.level] *= 2;
    } else if (median < this.fastMs && this.level > 0 && nowMs >= this.retryAt[this.level - 1]) next--;
    if (next === this.level) return null;
    this.level = next;
    this.lastChange = nowMs;
    this.intervals = [];
    this.stamps = [];
    return this.current;
  }
}

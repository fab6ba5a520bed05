import { describe, expect, it } from 'vitest';
import { QualityGovernor, qualityLevels } from '../../src/render/quality-governor.ts';

/** Feeds frames at a fixed interval for `ms` and returns the levels it went through. */
function run(g: QualityGovernor, start: number, ms: number, interval: number): { t: number; seen: number[] } {
  const seen: number[] = [];
  let t = start;
  for (; t < start + ms; t += interval) if (g.frame(t)) seen.push(g.level);
  return { t, seen };
}

describe('adaptive render quality', () => {
  it('lists levels from best to cheapest for the device pixel ratio', () => {
    expect(qualityLevels(2)).toEqual([
      { pixelRatio: 2, shadows: true },
      { pixelRatio: 1, shadows: true },
      { pixelRatio: 0.75, shadows: true },
      { pixelRatio: 0.5, shadows: true },
      { pixelRatio: 0.5, shadows: false },
    ]);
    expect(qualityLevels(1).map((l) => l.pixelRatio)).toEqual([1, 0.75, 0.5, 0.5]);
  });

  it('steps down one level per cooldown while frames are slow, then holds', () => {
    const g = new QualityGovernor(qualityLevels(1));
    const slow = run(g, 0, 20_000, 100); // 10 fps
    expect(slow.seen).toEqual([1, 2, 3]);
    expect(g.current).toEqual({ pixelRatio: 0.5, shadows: false });
  });

  it('keeps full quality at 60 fps and comes back up when frames get fast again', () => {
    const g = new QualityGovernor(qualityLevels(1));
    expect(run(g, 0, 10_000, 1000 / 60).seen).toEqual([]);
    const a = run(g, 10_000, 5_000, 80);
    expect(g.level).toBeGreaterThan(0);
    run(g, a.t, 20_000, 1000 / 60);
    expect(g.level).toBe(0);
  });

  it('does not take pauses (a still picture is not redrawn) for slow frames', () => {
    const g = new QualityGovernor(qualityLevels(1));
    let t = 0;
    for (let i = 0; i < 200; i++) {
      t += 1000;
      g.frame(t);
      g.frame(t + 16);
    }
    expect(g.level).toBe(0);
  });

  it('holds between the two thresholds (no oscillation)', () => {
    const g = new QualityGovernor(qualityLevels(2));
    const slow = run(g, 0, 6_000, 100);
    expect(g.level).toBeGreaterThan(0);
    // Once the window holds only 30 ms frames (33 fps: neither slow nor fast), nothing changes.
    const settle = run(g, slow.t, 2_000, 30);
    const level = g.level;
    expect(run(g, settle.t, 30_000, 30).seen).toEqual([]);
    expect(g.level).toBe(level);
  });

  it('does not oscillate when the cheaper level is fast and the better one slow', () => {
    // Frames cost 120 ms at levels 0-1 and 10 ms from level 2 on (say, the shadows are the cost).
    const g = new QualityGovernor(qualityLevels(1));
    const changes: [number, number][] = [];
    let t = 0;
    while (t < 120_000) {
      t += g.level <= 1 ? 120 : 10;
      if (g.frame(t)) changes.push([t, g.level]);
    }
    // Down to 2, then retries of level 1 ever more rarely: ~10 s, ~20 s, ~40 s apart.
    const ups = changes.filter(([, l]) => l === 1).map(([time]) => time);
    expect(ups.length).toBeGreaterThanOrEqual(2);
    expect(ups.length).toBeLessThanOrEqual(4);
    for (let i = 2; i < ups.length; i++)
      expect(ups[i] - ups[i - 1]).toBeGreaterThan(1.5 * (ups[i - 1] - ups[i - 2]));
    expect(g.level).toBeGreaterThanOrEqual(1);
  });
});

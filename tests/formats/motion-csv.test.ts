import { describe, expect, it } from 'vitest';
import type { Motion } from '../../src/core/types.ts';
import { MOTION_CSV_HEADER, readMotionCsv, writeMotionCsv } from '../../src/formats/motion-csv.ts';
import { encodeText } from '../../src/formats/text-encoding.ts';
import { formatError } from './format-error.ts';

// Six smooth test signals (degrees) of time; amplitudes and rates like laughter motion (2 to 5 Hz).
const SIGNALS = [
  (t: number) => 3 * Math.sin(2 * Math.PI * 2 * t),
  (t: number) => 1.5 * Math.cos(2 * Math.PI * 1.3 * t),
  (t: number) => -0.5 + 0.2 * t,
  (t: number) => 8 * Math.sin(2 * Math.PI * 0.5 * t) + 1,
  (t: number) => 0.7 * Math.sin(2 * Math.PI * 3 * t + 1),
  (_t: number) => -2,
];
/** Max |f''| of each signal, for the linear-interpolation error bound h^2/8 max|f''|. */
const SECOND_DERIV = [
  3 * (4 * Math.PI) ** 2,
  1.5 * (2.6 * Math.PI) ** 2,
  0,
  8 * Math.PI ** 2,
  0.7 * (6 * Math.PI) ** 2,
  0,
];

function sampled(fps: number, seconds: number): Motion {
  const n = Math.round(seconds * fps) + 1;
  return { fps, streams: SIGNALS.map((f) => Float64Array.from({ length: n }, (_, k) => f(k / fps))) };
}

describe('motion CSV', () => {
  it('round trip at 125 fps is exact to the written precision', () => {
    const m = sampled(125, 3);
    const text = writeMotionCsv(m);
    expect(text.split('\n')[0]).toBe(MOTION_CSV_HEADER);
    const back = readMotionCsv(text, 'm.csv');
    expect(back.fps).toBe(125);
    for (let s = 0; s < 6; s++) {
      expect(back.streams[s].length).toBe(376);
      for (let k = 0; k < 376; k++)
        expect(Math.abs(back.streams[s][k] - m.streams[s][k])).toBeLessThanOrEqual(5e-7);
    }
  });

  for (const fps of [100, 250, 30, 120]) {
    it(`a ${fps} fps file is resampled to 125 fps within the linear-interpolation bound`, () => {
      const m = sampled(fps, 2);
      const back = readMotionCsv(writeMotionCsv(m, { digits: 9 }), `m${fps}.csv`);
      expect(back.fps).toBe(125);
      expect(back.streams[0].length).toBe(251); // last row at exactly 2 s
      const h = 1 / fps;
      for (let s = 0; s < 6; s++) {
        const bound = (h * h * SECOND_DERIV[s]) / 8 + 1e-8;
        let worst = 0;
        for (let k = 0; k < 251; k++)
          worst = Math.max(worst, Math.abs(back.streams[s][k] - SIGNALS[s](k / 125)));
        expect(worst).toBeLessThanOrEqual(bound);
      }
    });
  }

  it('linear signals are reproduced exactly by the resampling, whatever the rate', () => {
    const lines = [MOTION_CSV_HEADER];
    for (let i = 0; i <= 60; i++) {
      const t = i / 60;
      lines.push([t.toFixed(9), 10 * t, -3 * t, 1, 2 * t, 0, 5 - t].join(','));
    }
    const back = readMotionCsv(lines.join('\n'), 'lin.csv');
    for (let k = 0; k <= 125; k++) {
      expect(back.streams[0][k]).toBeCloseTo((10 * k) / 125, 6);
      expect(back.streams[5][k]).toBeCloseTo(5 - k / 125, 6);
    }
  });

  it('a late first time holds the first row before it; CRLF, BOM and trailing blank lines are fine', () => {
    const rows = [MOTION_CSV_HEADER, '0.5,1,2,3,4,5,6', '0.6,2,2,3,4,5,6', '0.7,3,2,3,4,5,6', '', ''];
    const back = readMotionCsv(encodeText(rows.join('\r\n'), 'utf-8', true), 'late.csv');
    expect(back.streams[0].length).toBe(Math.floor(0.7 * 125 + 1e-6) + 1);
    expect(back.streams[0][0]).toBe(1);
    expect(back.streams[0][62]).toBe(1); // 0.496 s < 0.5 s
    expect(back.streams[0][75]).toBeCloseTo(2, 9); // 0.6 s
    expect(back.streams[0][80]).toBeCloseTo(2.4, 9); // 0.64 s
  });

  it('errors name file, line and column', () => {
    const ok = writeMotionCsv(sampled(125, 0.1));
    const lines = ok.split('\n');
    const withCell = (line: number, col: number, v: string) =>
      lines
        .map((l, i) =>
          i === line - 1
            ? l
                .split(',')
                .map((c, j) => (j === col - 1 ? v : c))
                .join(',')
            : l,
        )
        .join('\n');

    let e = formatError(() => readMotionCsv(withCell(4, 3, 'abc'), 'm.csv'));
    expect(e.message).toBe('m.csv: line 4, column 3 (head_yaw): expected a decimal number, found "abc"');
    e = formatError(() => readMotionCsv(withCell(5, 7, ''), 'm.csv'));
    expect(e.message).toContain('line 5, column 7 (torso_roll)');
    e = formatError(() => readMotionCsv(withCell(3, 2, 'NaN'), 'm.csv'));
    expect(e.message).toContain('line 3, column 2 (head_pitch)');
    e = formatError(() => readMotionCsv(lines.map((l, i) => (i === 5 ? `${l},9` : l)).join('\n'), 'm.csv'));
    expect(e.message).toBe('m.csv: line 6: expected 7 comma-separated cells, found 8');
    e = formatError(() => readMotionCsv(withCell(4, 1, '0.001'), 'm.csv'));
    expect(e.message).toMatch(
      /^m\.csv: line 4, column 1 \(time_s\): expected a time greater than the previous row's 0\.008/,
    );
    // a dropped frame breaks the constant rate
    e = formatError(() => readMotionCsv(lines.filter((_, i) => i !== 6).join('\n'), 'm.csv'));
    expect(e.message).toMatch(/^m\.csv: line 7, column 1 \(time_s\): expected a constant frame rate/);
  });

  it('a file cut in the middle of a row names that line', () => {
    const ok = writeMotionCsv(sampled(125, 0.1));
    const cut = ok.slice(0, ok.indexOf('\n', 200) + 12);
    const line = cut.split('\n').length;
    expect(formatError(() => readMotionCsv(cut, 'cut.csv')).message).toMatch(
      new RegExp(`^cut\\.csv: line ${line}: expected 7 comma-separated cells, found \\d`),
    );
  });

  it('wrong header, empty file, header only', () => {
    const body = '\n0,0,0,0,0,0,0\n';
    const swapped = 'time_s,head_yaw,head_pitch,head_roll,torso_pitch,torso_yaw,torso_roll';
    expect(formatError(() => readMotionCsv(swapped + body, 'h.csv')).message).toContain(
      'h.csv: line 1: expected the header',
    );
    expect(formatError(() => readMotionCsv(new Uint8Array(0), 'z.csv')).message).toContain('z.csv: line 1');
    expect(formatError(() => readMotionCsv(MOTION_CSV_HEADER, 'o.csv')).message).toBe(
      'o.csv: line 2: expected at least one data row, found none',
    );
  });
});

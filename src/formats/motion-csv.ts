/**
 * Motion CSV: header `time_s,head_pitch,head_yaw,head_roll,torso_pitch,torso_yaw,torso_roll`, one row
 * per frame, angles in degrees (convention in src/core/streams.ts), any constant frame rate.
 *
 * Reading resamples to the corpus grid (125 fps, frame k at k / 125 s from t = 0) by linear
 * interpolation. Times are taken as on the audio's clock: a first time t0 > 0 means the capture started
 * late, so frames before t0 hold the first row's values; rows before t = 0 are only used to
 * interpolate frame 0. The grid ends at the last row's time.
 */
import { FormatError } from '../core/errors.ts';
import { FPS, N_STREAMS, STREAMS } from '../core/streams.ts';
import type { Motion } from '../core/types.ts';
import { checkTextSize, MAX_ABS_VALUE, MAX_DURATION_S, MAX_MOTION_FRAMES } from './limits.ts';
import { resampleUniform } from './resample.ts';
import { decodeText } from './text-encoding.ts';

export const MOTION_CSV_COLUMNS = ['time_s', ...STREAMS] as const;
export const MOTION_CSV_HEADER = MOTION_CSV_COLUMNS.join(',');

const DECIMAL = /^[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?$/;
/** A step may differ from the mean step by this fraction before the rate is called non-constant. */
const UNIFORM_TOLERANCE = 0.05;

export interface MotionCsvData {
  /** Row times in seconds, as written. */
  times: Float64Array;
  /** The six angle columns, in STREAMS order. */
  streams: Float64Array[];
  /** Frame rate measured from the times (rows - 1) / (last - first). */
  fps: number;
}

/** Parse the rows of a motion CSV without resampling (checks header, cells, time order, constant rate). */
function parseMotionCsvRows(input: Uint8Array | string, file: string): MotionCsvData {
  checkTextSize(input, file);
  const { text } = decodeText(input);
  const lines = text.split('\n');
  let last = lines.length;
  while (last > 0 && lines[last - 1].trim() === '') last--;
  if (last === 0) throw new FormatError(file, 'line 1', `the header ${MOTION_CSV_HEADER}`, 'an empty file');
  const header = lines[0].replace(/\r$/, '').trim();
  if (header !== MOTION_CSV_HEADER) {
    throw new FormatError(
      file,
      'line 1',
      `the header ${MOTION_CSV_HEADER}`,
      JSON.stringify(header.slice(0, 200)),
    );
  }
  const rows = last - 1;
  if (rows < 1) throw new FormatError(file, 'line 2', 'at least one data row', 'none');
  if (rows > MAX_MOTION_FRAMES)
    throw new FormatError(
      file,
      `line ${MAX_MOTION_FRAMES + 2}`,
      `at most ${MAX_MOTION_FRAMES} rows (input limit)`,
      String(rows),
    );
  const times = new Float64Array(rows);
  const streams = Array.from({ length: N_STREAMS }, () => new Float64Array(rows));
  for (let r = 0; r < rows; r++) {
    const lineNo = r + 2;
    const line = lines[r + 1].replace(/\r$/, '');
    const cells = line.split(',');
    if (cells.length !== MOTION_CSV_COLUMNS.length) {
      throw new FormatError(
        file,
        `line ${lineNo}`,
        `${MOTION_CSV_COLUMNS.length} comma-separated cells`,
        `${cells.length}`,
      );
    }
    for (let c = 0; c < cells.length; c++) {
      const cell = cells[c].trim();
      const v = DECIMAL.test(cell) ? Number(cell) : Number.NaN;
      if (!Number.isFinite(v)) {
        throw new FormatError(
          file,
          `line ${lineNo}, column ${c + 1} (${MOTION_CSV_COLUMNS[c]})`,
          'a decimal number',
          JSON.stringify(cell.slice(0, 40)),
        );
      }
      // Times are bounded because the reader allocates the resampled grid up to the last one.
      const limit = c === 0 ? MAX_DURATION_S : MAX_ABS_VALUE;
      if (Math.abs(v) > limit) {
        throw new FormatError(
          file,
          `line ${lineNo}, column ${c + 1} (${MOTION_CSV_COLUMNS[c]})`,
          c === 0
            ? `a time within +-${MAX_DURATION_S} s (input limit)`
            : `an angle of magnitude at most ${MAX_ABS_VALUE} (input limit)`,
          cell.slice(0, 40),
        );
      }
      if (c === 0) times[r] = v;
      else streams[c - 1][r] = v;
    }
    if (r > 0 && times[r] <= times[r - 1]) {
      throw new FormatError(
        file,
        `line ${lineNo}, column 1 (time_s)`,
        `a time greater than the previous row's ${times[r - 1]}`,
        String(times[r]),
      );
    }
  }
  let fps = FPS;
  if (rows > 1) {
    // Reference step = the median step, so the row after a dropped frame is the one reported.
    const steps = new Float64Array(rows - 1);
    for (let r = 1; r < rows; r++) steps[r - 1] = times[r] - times[r - 1];
    const dt = Float64Array.from(steps).sort()[(rows - 1) >> 1];
    for (let r = 1; r < rows; r++) {
      const step = steps[r - 1];
      if (Math.abs(step - dt) > UNIFORM_TOLERANCE * dt) {
        throw new FormatError(
          file,
          `line ${r + 2}, column 1 (time_s)`,
          `a constant frame rate (step ${dt.toPrecision(6)} s +- ${UNIFORM_TOLERANCE * 100}%)`,
          `a step of ${step.toPrecision(6)} s`,
        );
      }
    }
    fps = (rows - 1) / (times[rows - 1] - times[0]);
  }
  return { times, streams, fps };
}

/** Read a motion CSV and resample it to `fps` (default 125, the corpus rate). */
export function readMotionCsv(
  input: Uint8Array | string,
  file: string,
  options: { fps?: number } = {},
): Motion {
  const fps = options.fps ?? FPS;
  const data = parseMotionCsvRows(input, file);
  const n = data.times.length;
  const dt = n > 1 ? (data.times[n - 1] - data.times[0]) / (n - 1) : 1 / fps;
  const streams = resampleUniform(data.streams, data.times[0], dt, fps);
  if (streams[0].length === 0) {
    throw new FormatError(
      file,
      'column 1 (time_s)',
      'times reaching t >= 0',
      `last time ${data.times[n - 1]}`,
    );
  }
  return { fps, streams };
}

function fmt(x: number, digits: number): string {
  if (!Number.isFinite(x)) throw new RangeError(`motion value ${x} is not finite`);
  const s = x.toFixed(digits);
  // Trim trailing zeros: 1.500000 -> 1.5, 2.000000 -> 2, -0.000000 -> 0.
  const t = s.includes('.') ? s.replace(/\.?0+$/, '') : s;
  return t === '-0' ? '0' : t;
}

/**
 * Write a motion as CSV at its own frame rate (row k at k / motion.fps). `digits` decimals for angles
 * (default 6, i.e. 1e-6 degree); times get enough decimals to be exact at usual rates.
 */
export function writeMotionCsv(motion: Motion, options: { digits?: number } = {}): string {
  const digits = options.digits ?? 6;
  if (motion.streams.length !== N_STREAMS) {
    throw new RangeError(`motion has ${motion.streams.length} streams, expected ${N_STREAMS}`);
  }
  const n = motion.streams[0].length;
  const parts: string[] = [MOTION_CSV_HEADER];
  for (let k = 0; k < n; k++) {
    let row = fmt(k / motion.fps, 9);
    for (let s = 0; s < N_STREAMS; s++) row += `,${fmt(motion.streams[s][k], digits)}`;
    parts.push(row);
  }
  return `${parts.join('\n')}\n`;
}

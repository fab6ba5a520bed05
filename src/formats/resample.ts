/**
 * Resampling of motion streams onto the corpus grid (frame k at k / fps seconds from t = 0) by linear
 * interpolation between the source samples. Before the first source time the first value is held;
 * the grid stops at the last source time (no extrapolation past the end of the recording).
 */

/** True when two rates are equal up to rounding of a printed frame time. */
function sameRate(a: number, b: number): boolean {
  return Math.abs(a - b) <= 1e-6 * Math.max(a, b);
}

/**
 * Resample streams sampled at times t0 + i * dt (uniform) onto k / fps, k = 0..floor(tEnd * fps).
 * When the source already is on the target grid (same rate, t0 = 0) the values are copied exactly.
 */
export function resampleUniform(
  streams: readonly Float64Array[],
  t0: number,
  dt: number,
  fps: number,
): Float64Array[] {
  const n = streams[0]?.length ?? 0;
  if (n === 0) return streams.map(() => new Float64Array(0));
  const tEnd = t0 + (n - 1) * dt;
  if (tEnd < 0) return streams.map(() => new Float64Array(0));
  if (sameRate(1 / dt, fps) && Math.abs(t0) < 1e-6 * dt) return streams.map((s) => Float64Array.from(s));
  // 1e-6 frame of slack so a last time printed as 36.99999 still yields the frame at 37 s.
  const frames = Math.floor(tEnd * fps + 1e-6) + 1;
  return streams.map((src) => {
    const out = new Float64Array(frames);
    for (let k = 0; k < frames; k++) {
      const u = (k / fps - t0) / dt;
      if (u <= 0) out[k] = src[0];
      else if (u >= n - 1) out[k] = src[n - 1];
      else {
        const i = Math.floor(u);
        const f = u - i;
        out[k] = src[i] + f * (src[i + 1] - src[i]);
      }
    }
    return out;
  });
}

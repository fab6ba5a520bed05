/**
 * Integer-factor decimation to about `targetRate` (windowed-sinc low-pass, Blackman, 31 taps) so the
 * live windows cost the analysis a third of the work at 48 kHz; pitch (< 1000 Hz) and the energy
 * envelope are unaffected.
 */
export function decimateTo(
  x: Float32Array,
  rate: number,
  targetRate = 16000,
): { samples: Float32Array; rate: number } {
  const q = Math.floor(rate / targetRate);
  if (q <= 1) return { samples: x, rate };
  const taps = 31;
  const fc = 0.45 / q;
  const h = new Float64Array(taps);
  let sum = 0;
  for (let i = 0; i < taps; i++) {
    const m = i - (taps - 1) / 2;
    const sinc = m === 0 ? 2 * fc : Math.sin(2 * Math.PI * fc * m) / (Math.PI * m);
    h[i] =
      sinc *
      (0.42 -
        0.5 * Math.cos((2 * Math.PI * i) / (taps - 1)) +
        0.08 * Math.cos((4 * Math.PI * i) / (taps - 1)));
    sum += h[i];
  }
  const n = Math.floor(x.length / q);
  const y = new Float32Array(n);
  const half = (taps - 1) / 2;
  for (let k = 0; k < n; k++) {
    let acc = 0;
    const c = k * q;
    for (let i = 0; i < taps; i++) {
      const j = c + i - half;
      if (j >= 0 && j < x.length) acc += h[i] * x[j];
    }
    y[k] = acc / sum;
  }
  return { samples: y, rate: rate / q };
}

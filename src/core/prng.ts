/**
 * The project's one source of randomness: sfc32 (Chris Doty-Humphrey's Small Fast Counting generator),
 * seeded through splitmix32. Only 32-bit integer ops (Math.imul, >>>), so a seed gives the same stream
 * in Node, in a worker and in the page; the normal draws take their logarithm from portable-math.ts
 * (engines round Math.log differently in the last bit), so they are the same too. Never use Math.random
 * in the core.
 */
import { log } from './portable-math.ts';

function splitmix32(state: number): () => number {
  let s = state >>> 0;
  return () => {
    s = (s + 0x9e3779b9) >>> 0;
    let z = s;
    z = Math.imul(z ^ (z >>> 16), 0x85ebca6b);
    z = Math.imul(z ^ (z >>> 13), 0xc2b2ae35);
    return (z ^ (z >>> 16)) >>> 0;
  };
}

/** FNV-1a hash of a string, for deriving named sub-streams. */
export function hashString(text: string): number {
  let h = 0x811c9dc5;
  for (let i = 0; i < text.length; i++) {
    h ^= text.charCodeAt(i);
    h = Math.imul(h, 0x01000193);
  }
  return h >>> 0;
}

/**
 * The index Rng.categorical draws for the uniform u in [0, 1) from weights[from .. from + n): the total
 * times u, minus the weights in order until it falls below 0 (rounding can leave it >= 0 at the end: then
 * the last positive weight). Exported for samplers that draw u before they know the weights' exact values.
 */
export function categoricalIndex(
  u: number,
  weights: ArrayLike<number>,
  n = weights.length,
  from = 0,
): number {
  let total = 0;
  for (let i = 0; i < n; i++) total += weights[from + i];
  let r = u * total;
  for (let i = 0; i < n; i++) {
    r -= weights[from + i];
    if (r < 0) return i;
  }
  for (let i = n - 1; i >= 0; i--) if (weights[from + i] > 0) return i;
  return n - 1;
}

export class Rng {
  /**
   * sfc32's words a, b, c, d. An Int32Array rather than four fields: V8 gave the fields a double
   * representation (the seeds are uint32), and every step converted and boxed, 2-3x slower per draw.
   */
  private readonly s = new Int32Array(4);
  private spareNormal: number | null = null;
  readonly seed: number;

  constructor(seed: number | string = 1) {
    this.seed = typeof seed === 'string' ? hashString(seed) : seed >>> 0;
    const sm = splitmix32(this.seed);
    const s = this.s;
    s[0] = sm();
    s[1] = sm();
    s[2] = sm();
    s[3] = sm();
    for (let i = 0; i < 12; i++) this.nextUint32();
  }

  /**
   * sfc32's four state words, live: a sampler that steps the generator outside JS (the WebAssembly
   * kernels, models/wasm/) reads them before and writes them back after, and the stream goes on as if
   * it had been stepped here.
   */
  get words(): Int32Array {
    return this.s;
  }

  /**
   * The second normal of the last polar draw, not yet returned (null: none): with `words`, the whole
   * state a kernel that draws normals outside JS (voice/wasm/) reads before and writes back after.
   */
  get pendingNormal(): number | null {
    return this.spareNormal;
  }

  set pendingNormal(z: number | null) {
    this.spareNormal = z;
  }

  /** Uniform 32-bit unsigned integer. */
  nextUint32(): number {
    const s = this.s;
    const a = s[0];
    const b = s[1];
    const c = s[2];
    const d = s[3];
    const t = (((a + b) | 0) + d) | 0;
    s[3] = (d + 1) | 0;
    s[0] = b ^ (b >>> 9);
    s[1] = (c + (c << 3)) | 0;
    s[2] = (((c << 21) | (c >>> 11)) + t) | 0;
    return t >>> 0;
  }

  /** Uniform in [0, 1), 53-bit resolution. */
  next(): number {
    const hi = this.nextUint32() >>> 5;
    const lo = this.nextUint32() >>> 6;
    return (hi * 67108864 + lo) / 9007199254740992;
  }

  /** Uniform in [lo, hi). */
  uniform(lo: number, hi: number): number {
    return lo + (hi - lo) * this.next();
  }

  /** Uniform integer in [0, n). */
  int(n: number): number {
    return Math.floor(this.next() * n);
  }

  /** Standard normal (Marsaglia polar method; caches the second draw). */
  normal(mean = 0, sd = 1): number {
    if (this.spareNormal !== null) {
      const z = this.spareNormal;
      this.spareNormal = null;
      return mean + sd * z;
    }
    let u = 0;
    let v = 0;
    let s = 0;
    do {
      u = 2 * this.next() - 1;
      v = 2 * this.next() - 1;
      s = u * u + v * v;
    } while (s >= 1 || s === 0);
    const f = Math.sqrt((-2 * log(s)) / s);
    this.spareNormal = v * f;
    return mean + sd * u * f;
  }

  /** Index drawn with probability proportional to weights[i] (weights >= 0, not all zero). */
  categorical(weights: ArrayLike<number>, n = weights.length): number {
    return categoricalIndex(this.next(), weights, n);
  }

  /** Log-normal with the given median and log-sd. */
  logNormal(median: number, logSd: number): number {
    return median * Math.exp(this.normal(0, logSd));
  }

  /** An independent generator for a named sub-task, derived from this one's seed (not its state). */
  fork(label: string | number): Rng {
    return new Rng((this.seed ^ hashString(String(label))) >>> 0);
  }
}

/**
 * The face of src/face/synthesize-face.ts frame by frame, for phones decided on line: the same
 * per-phone targets, followers, blink process and shape mixing (faceFrame), stepped one frame at a time.
 * The one difference: the energy is normalised to the loudest frame of the last `historySeconds` (the
 * whole track's loudest is not known yet).
 */
import type { Intensity, Phone } from '../core/phonemes.ts';
import { Rng } from '../core/prng.ts';
import { FACE_SHAPES } from '../face/face-shapes.ts';
import {
  BLINK,
  blinkWeight,
  clamp01,
  FACE_FOLLOWERS,
  FUNNEL,
  faceFrame,
  JAW,
  LAUGHING,
  nextBlink,
} from '../face/synthesize-face.ts';

export class IncrementalFace {
  readonly fps: number;
  private readonly rng: Rng;
  private readonly asym: number;
  private readonly k: Record<keyof typeof FACE_FOLLOWERS, [number, number]>;
  private readonly y = { jaw: 0, funnel: 0, laugh: 0, high: 0 };
  private readonly loud: Float64Array;
  private t = 0;
  private blinkAt: number;
  private readonly out = new Float32Array(FACE_SHAPES.length);

  constructor(options: { seed: number; fps: number; historySeconds?: number }) {
    this.fps = options.fps;
    this.rng = new Rng(options.seed);
    // The same draws in the same order as synthesizeFace: the asymmetry, then the blinks.
    this.asym = 1 + this.rng.normal(0, 0.04);
    this.blinkAt = this.rng.uniform(BLINK.firstMin, BLINK.firstMax);
    const coef = (tau: number) => 1 - Math.exp(-1 / (this.fps * tau));
    this.k = Object.fromEntries(
      Object.entries(FACE_FOLLOWERS).map(([name, [a, r]]) => [name, [coef(a), coef(r)]]),
    ) as IncrementalFace['k'];
    this.loud = new Float64Array(Math.max(1, Math.round((options.historySeconds ?? 10) * this.fps))).fill(
      Number.NEGATIVE_INFINITY,
    );
  }

  get names(): readonly string[] {
    return FACE_SHAPES;
  }

  /** One frame: its phone, intensity and energy (dB); returns the shape weights (FACE_SHAPES order, reused). */
  push(label: Phone, intensity: Intensity | null, db: number): Float32Array {
    this.loud[this.t % this.loud.length] = Number.isFinite(db) ? db : Number.NEGATIVE_INFINITY;
    let max = Number.NEGATIVE_INFINITY;
    for (const v of this.loud) if (v > max) max = v;
    const energy = Number.isFinite(max) && Number.isFinite(db) ? clamp01((db - (max - 40)) / 40) : 0;
    const boost = intensity === 'high' ? 1.25 : 1;
    const e = 0.35 + 0.65 * energy;
    const target = {
      jaw: clamp01(JAW[label] * boost * e),
      funnel: clamp01((FUNNEL[label] ?? 0) * e),
      laugh: LAUGHING[label] * (intensity === 'high' ? 1 : 0.65),
      high: intensity === 'high' ? 1 : 0,
    };
    for (const name of ['jaw', 'funnel', 'laugh', 'high'] as const) {
      const [ka, kr] = this.k[name];
      const x = target[name];
      this.y[name] += (x > this.y[name] ? ka : kr) * (x - this.y[name]);
    }
    const time = this.t / this.fps;
    while (time >= this.blinkAt + BLINK.close + BLINK.hold + BLINK.open)
      this.blinkAt = nextBlink(this.rng, this.blinkAt);
    const blink = blinkWeight(time - this.blinkAt);
    this.t++;
    return faceFrame(this.y.jaw, this.y.funnel, this.y.laugh, this.y.high, blink, this.asym, this.out);
  }
}

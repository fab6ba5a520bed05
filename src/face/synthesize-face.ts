import type { Phone } from '../core/phonemes.ts';
import { Rng } from '../core/prng.ts';
import type { PhoneSegment } from '../core/types.ts';
import { FACE_SHAPES, type FaceShape, type FaceTrack } from './face-shapes.ts';

/**
 * Face track of a laugh from its phones and (optionally) its energy, DOM-free and seeded.
 * Laughter's facial display is the Duchenne smile (AU6 cheek raiser + AU12 lip corner puller)
 * held through the episode, with the jaw opening on each vowel-like pulse (AU25/26/27) in
 * proportion to the sound's energy, the brows raised on intense laughs, and blinks.
 */
export interface FaceOptions {
  seed?: number;
  /** Frame rate of the track; 60 is plenty for a face. */
  fps?: number;
  /** Duration in seconds; default: end of the last phone or of the energy track. */
  duration?: number;
  /** Energy in dB on its own grid (e.g. AudioFeatures.energyDb at 125 fps). */
  energyDb?: Float64Array;
  energyFps?: number;
}

/** Jaw opening each phone asks for (0 closed, 1 wide), before intensity and energy. */
export const JAW: Record<Phone, number> = {
  sil: 0,
  ne: 0.04,
  click: 0.08,
  nasal: 0.03,
  plosive: 0.12,
  fricative: 0.3,
  ic: 0.35,
  e: 0.55,
  o: 0.6,
  grunt: 0.22,
  cackle: 0.75,
  a: 0.85,
};
/** Lip rounding: only the back rounded vowel asks for it. */
export const FUNNEL: Partial<Record<Phone, number>> = { o: 0.55, grunt: 0.15 };
/** How much a phone counts as "laughing" for the slow smile envelope. */
export const LAUGHING: Record<Phone, number> = {
  sil: 0,
  ne: 0.5,
  click: 0.3,
  nasal: 0.5,
  plosive: 0.6,
  fricative: 0.8,
  ic: 0.9,
  e: 1,
  o: 1,
  grunt: 0.7,
  cackle: 1,
  a: 1,
};

/** x clamped to [0, 1] (shape weights). */
export const clamp01 = (x: number): number => (x < 0 ? 0 : x > 1 ? 1 : x);

/**
 * Attack and release time constants (seconds) of the followers that turn the per-frame targets into
 * the face's curves; the smile builds within about half a second and lingers after the laugh
 * (Duchenne display).
 */
export const FACE_FOLLOWERS = {
  jaw: [0.035, 0.07],
  funnel: [0.05, 0.08],
  laugh: [0.35, 1.4],
  high: [0.4, 0.9],
} as const;

/** First-order follower with separate attack and release time constants (seconds). */
function follow(target: Float32Array, fps: number, attack: number, release: number): Float32Array {
  const out = new Float32Array(target.length);
  const ka = 1 - Math.exp(-1 / (fps * attack));
  const kr = 1 - Math.exp(-1 / (fps * release));
  let y = 0;
  for (let k = 0; k < target.length; k++) {
    const x = target[k];
    y += (x > y ? ka : kr) * (x - y);
    out[k] = y;
  }
  return out;
}

/** Energy normalized to [0, 1] over the 40 dB below the loudest frame, resampled to fps. */
function energyEnvelope(energyDb: Float64Array, energyFps: number, fps: number, n: number): Float32Array {
  let max = Number.NEGATIVE_INFINITY;
  for (const v of energyDb) if (Number.isFinite(v) && v > max) max = v;
  const out = new Float32Array(n);
  if (!Number.isFinite(max)) return out;
  for (let k = 0; k < n; k++) {
    const j = Math.min(energyDb.length - 1, Math.round((k / fps) * energyFps));
    const v = j >= 0 ? energyDb[j] : Number.NEGATIVE_INFINITY;
    out[k] = Number.isFinite(v) ? clamp01((v - (max - 40)) / 40) : 0;
  }
  return out;
}

export function synthesizeFace(phones: readonly PhoneSegment[], options: FaceOptions = {}): FaceTrack {
  const fps = options.fps ?? 60;
  const energyFps = options.energyFps ?? 125;
  const lastPhone = phones.length > 0 ? phones[phones.length - 1].end : 0;
  const energyDur = options.energyDb ? options.energyDb.length / energyFps : 0;
  const duration = options.duration ?? Math.max(lastPhone, energyDur);
  const n = Math.max(1, Math.ceil(duration * fps));
  const rng = new Rng(options.seed ?? 1);
  const energy = options.energyDb ? energyEnvelope(options.energyDb, energyFps, fps, n) : null;

  // Per-frame targets from the phone under each frame.
  const jawT = new Float32Array(n);
  const funnelT = new Float32Array(n);
  const laughT = new Float32Array(n);
  const highT = new Float32Array(n);
  for (const seg of phones) {
    const k0 = Math.max(0, Math.round(seg.start * fps));
    const k1 = Math.min(n, Math.round(seg.end * fps));
    const boost = seg.intensity === 'high' ? 1.25 : 1;
    for (let k = k0; k < k1; k++) {
      // Energy shapes the opening inside the phone: loud pulses open wide, their tails close.
      const e = energy ? 0.35 + 0.65 * energy[k] : 1;
      jawT[k] = clamp01(JAW[seg.label] * boost * e);
      funnelT[k] = clamp01((FUNNEL[seg.label] ?? 0) * e);
      laughT[k] = LAUGHING[seg.label] * (seg.intensity === 'high' ? 1 : 0.65);
      highT[k] = seg.intensity === 'high' ? 1 : 0;
    }
  }
  if (phones.length === 0 && energy) {
    // Text-free input: the jaw follows the energy alone.
    for (let k = 0; k < n; k++) {
      jawT[k] = clamp01(0.8 * energy[k] * energy[k]);
      laughT[k] = energy[k] > 0.3 ? 0.8 : 0;
    }
  }

  const F = FACE_FOLLOWERS;
  const jaw = follow(jawT, fps, F.jaw[0], F.jaw[1]);
  const funnel = follow(funnelT, fps, F.funnel[0], F.funnel[1]);
  const laugh = follow(laughT, fps, F.laugh[0], F.laugh[1]);
  const high = follow(highT, fps, F.high[0], F.high[1]);

  const asym = 1 + rng.normal(0, 0.04);
  const blink = blinkTrack(rng, fps, n, duration);
  const values = FACE_SHAPES.map(() => new Float32Array(n));
  const frame = new Float32Array(FACE_SHAPES.length);
  for (let k = 0; k < n; k++) {
    faceFrame(jaw[k], funnel[k], laugh[k], high[k], blink[k], asym, frame);
    for (let i = 0; i < frame.length; i++) values[i][k] = frame[i];
  }
  return { fps, names: FACE_SHAPES, values };
}

/** Blinks: a renewal process (gamma-like gaps, 2-5 s) with 60 ms close, 40 ms hold, 110 ms open. */
export const BLINK = {
  close: 0.06,
  hold: 0.04,
  open: 0.11,
  firstMin: 0.4,
  firstMax: 2.5,
  gapLogMean: 3,
  gapLogSd: 0.35,
};

/** How closed the lids are (0..1) u seconds after a blink started. */
export function blinkWeight(u: number): number {
  const { close, hold, open } = BLINK;
  if (u < 0 || u >= close + hold + open) return 0;
  const w = u < close ? u / close : u < close + hold ? 1 : 1 - (u - close - hold) / open;
  return clamp01(w);
}

/** The next blink's start after one that started at t. */
export function nextBlink(rng: Rng, t: number): number {
  const { close, hold, open } = BLINK;
  return t + rng.logNormal(BLINK.gapLogMean, BLINK.gapLogSd) + close + hold + open;
}

function blinkTrack(rng: Rng, fps: number, n: number, duration: number): Float32Array {
  const { close, hold, open } = BLINK;
  const blink = new Float32Array(n);
  let t = rng.uniform(BLINK.firstMin, BLINK.firstMax);
  while (t < duration) {
    const k0 = Math.round(t * fps);
    const k1 = Math.round((t + close + hold + open) * fps);
    for (let k = Math.max(0, k0); k < Math.min(n, k1); k++)
      blink[k] = Math.max(blink[k], blinkWeight(k / fps - t));
    t = nextBlink(rng, t);
  }
  return blink;
}

/**
 * One frame of the face (FACE_SHAPES order) from the followed jaw, funnel, laugh and high-intensity
 * envelopes and the blink: the smile and cheeks from the laugh envelope (AU6 comes with strong AU12,
 * the eyes narrow as the cheeks rise, more on high intensity), the brows on intense laughs; a
 * squinting eye has less left to close. `asym` makes the two sides differ a little.
 */
export function faceFrame(
  jaw: number,
  funnel: number,
  laugh: number,
  high: number,
  blink: number,
  asym: number,
  out: Float32Array,
): Float32Array {
  const s = clamp01(0.15 + 0.85 * laugh);
  const smileL = clamp01(s * asym);
  const smileR = clamp01(s / asym);
  const c = clamp01(laugh * (0.55 + 0.45 * high));
  // Rounded to single precision where the track stores them, as the shapes that read them see them.
  const cheekL = Math.fround(clamp01(c * asym));
  const cheekR = Math.fround(clamp01(c / asym));
  const squintL = Math.fround(clamp01(0.75 * cheekL + 0.1 * jaw));
  const squintR = Math.fround(clamp01(0.75 * cheekR + 0.1 * jaw));
  const brow = clamp01((high - 0.35) * 1.4) * clamp01(laugh * 1.5);
  const byName: Record<FaceShape, number> = {
    jawOpen: jaw,
    mouthFunnel: funnel,
    mouthSmileLeft: smileL,
    mouthSmileRight: smileR,
    cheekSquintLeft: cheekL,
    cheekSquintRight: cheekR,
    eyeSquintLeft: squintL,
    eyeSquintRight: squintR,
    eyeBlinkLeft: clamp01(blink * (1 - 0.4 * squintL)),
    eyeBlinkRight: clamp01(blink * (1 - 0.4 * squintR)),
    browInnerUp: brow,
  };
  FACE_SHAPES.forEach((name, i) => {
    out[i] = byName[name];
  });
  return out;
}

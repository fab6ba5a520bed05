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
const JAW: Record<Phone, number> = {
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
const FUNNEL: Partial<Record<Phone, number>> = { o: 0.55, grunt: 0.15 };
/** How much a phone counts as "laughing" for the slow smile envelope. */
const LAUGHING: Record<Phone, number> = {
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

const clamp01 = (x: number): number => (x < 0 ? 0 : x > 1 ? 1 : x);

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

  const jaw = follow(jawT, fps, 0.035, 0.07);
  const funnel = follow(funnelT, fps, 0.05, 0.08);
  // The smile builds within about half a second and lingers after the laugh (Duchenne display).
  const laugh = follow(laughT, fps, 0.35, 1.4);
  const high = follow(highT, fps, 0.4, 0.9);

  const asym = 1 + rng.normal(0, 0.04);
  const smileL = new Float32Array(n);
  const smileR = new Float32Array(n);
  const cheekL = new Float32Array(n);
  const cheekR = new Float32Array(n);
  const squintL = new Float32Array(n);
  const squintR = new Float32Array(n);
  const brow = new Float32Array(n);
  for (let k = 0; k < n; k++) {
    const s = clamp01(0.15 + 0.85 * laugh[k]);
    smileL[k] = clamp01(s * asym);
    smileR[k] = clamp01(s / asym);
    // AU6 comes with strong AU12; the eyes narrow as the cheeks rise, more on high intensity.
    const c = clamp01(laugh[k] * (0.55 + 0.45 * high[k]));
    cheekL[k] = clamp01(c * asym);
    cheekR[k] = clamp01(c / asym);
    squintL[k] = clamp01(0.75 * cheekL[k] + 0.1 * jaw[k]);
    squintR[k] = clamp01(0.75 * cheekR[k] + 0.1 * jaw[k]);
    brow[k] = clamp01((high[k] - 0.35) * 1.4) * clamp01(laugh[k] * 1.5);
  }

  // Blinks: a renewal process (gamma-like gaps, 2-5 s) with 60 ms close, 40 ms hold, 110 ms open.
  const blink = new Float32Array(n);
  let t = rng.uniform(0.4, 2.5);
  while (t < duration) {
    const close = 0.06;
    const hold = 0.04;
    const open = 0.11;
    const k0 = Math.round(t * fps);
    const k1 = Math.round((t + close + hold + open) * fps);
    for (let k = Math.max(0, k0); k < Math.min(n, k1); k++) {
      const u = k / fps - t;
      const w = u < close ? u / close : u < close + hold ? 1 : 1 - (u - close - hold) / open;
      blink[k] = Math.max(blink[k], clamp01(w));
    }
    t += rng.logNormal(3, 0.35) + close + hold + open;
  }
  const blinkL = new Float32Array(n);
  const blinkR = new Float32Array(n);
  for (let k = 0; k < n; k++) {
    // A squinting eye has less left to close.
    blinkL[k] = clamp01(blink[k] * (1 - 0.4 * squintL[k]));
    blinkR[k] = clamp01(blink[k] * (1 - 0.4 * squintR[k]));
  }

  const byName: Record<FaceShape, Float32Array> = {
    jawOpen: jaw,
    mouthFunnel: funnel,
    mouthSmileLeft: smileL,
    mouthSmileRight: smileR,
    cheekSquintLeft: cheekL,
    cheekSquintRight: cheekR,
    eyeSquintLeft: squintL,
    eyeSquintRight: squintR,
    eyeBlinkLeft: blinkL,
    eyeBlinkRight: blinkR,
    browInnerUp: brow,
  };
  return { fps, names: FACE_SHAPES, values: FACE_SHAPES.map((s) => byName[s]) };
}

/**
 * The TPLHMM context vector phi_t (paper eq. 1; ../shared/algorithms.md 2.1 and 2.4), one per motion frame:
 *
 *   phi_t = [1, z_pitch, z_energy, z_dpitch, z_denergy, z_voiced]
 *
 * - z_pitch: log2(F0) z-scored with the mean/sd of the VOICED training frames; 0 (the mean) on unvoiced frames.
 * - z_energy: intensity in dB, floored at `energyFloorDb` (digital silence is -300 dB), z-scored over all frames.
 * - z_dpitch, z_denergy: regression deltas over +-2 frames, d_t = (x_{t+1} - x_{t-1} + 2 (x_{t+2} - x_{t-2})) / 10
 *   of log2 F0 (0 unless all 5 frames are voiced) and of floored dB, divided by their training sd.
 * - z_voiced: the voicing flag (1 voiced, 0 unvoiced) z-scored, so that phi = [1, 0, ..., 0] is the average
 *   context; that neutral vector is what synthesis uses when no audio features are given.
 * Every z is clipped to [-4, 4]. The constants come from the training data and are stored in the bundle.
 */
import type { AudioFeatures } from '../core/types.ts';

export const CONTEXT_FEATURE_NAMES = [
  'bias',
  'z_log2f0',
  'z_energy',
  'z_dlog2f0',
  'z_denergy',
  'z_voiced',
] as const;
export const CONTEXT_DIM = CONTEXT_FEATURE_NAMES.length;
const CLIP = 4;

export interface FeatureNormalization {
  names: string[];
  log2f0Mean: number;
  log2f0Sd: number;
  energyFloorDb: number;
  energyMean: number;
  energySd: number;
  dLog2f0Sd: number;
  dEnergySd: number;
  voicedMean: number;
  voicedSd: number;
  clip: number;
}

interface Raw {
  /** Recording frame of index 0. */
  offset: number;
  log2f0: Float64Array; // NaN when unvoiced
  energy: Float64Array; // floored dB
  dLog2f0: Float64Array; // NaN when undefined
  dEnergy: Float64Array;
}

/** Regression delta over +-2 frames with edge clamping (no inner closure: this runs per frame). */
function delta(x: Float64Array, t: number): number {
  return deltaAt(x, t, x.length - 1);
}

/** Raw features of frames [from, to) of the recording (deltas read up to 2 frames beyond). */
function raw(f: AudioFeatures, energyFloorDb: number, from = 0, to = f.pitchHz.length): Raw {
  const n = f.pitchHz.length;
  const a = Math.max(0, from - 2);
  const b = Math.min(n, to + 2);
  const m = Math.max(0, b - a);
  const log2f0 = new Float64Array(m);
  const energy = new Float64Array(m);
  for (let t = 0; t < m; t++) {
    const p = f.pitchHz[a + t];
    log2f0[t] = p > 0 ? Math.log2(p) : Number.NaN;
    const e = f.energyDb[a + t];
    energy[t] = Number.isFinite(e) ? Math.max(e, energyFloorDb) : energyFloorDb;
  }
  // Deltas use the whole recording's edges: clamp indices to [0, n) in the recording's frame numbers.
  const dLog2f0 = new Float64Array(m);
  const dEnergy = new Float64Array(m);
  for (let t = 0; t < m; t++) {
    const k = a + t;
    if (k - 2 < a && a > 0) {
      dLog2f0[t] = Number.NaN;
      dEnergy[t] = Number.NaN;
      continue;
    }
    if (k + 2 >= b && b < n) {
      dLog2f0[t] = Number.NaN;
      dEnergy[t] = Number.NaN;
      continue;
    }
    dLog2f0[t] = delta(log2f0, t);
    dEnergy[t] = delta(energy, t);
  }
  return { offset: a, log2f0, energy, dLog2f0, dEnergy };
}

function meanSd(values: Iterable<number>): { mean: number; sd: number } {
  let n = 0;
  let s = 0;
  let s2 = 0;
  for (const v of values) {
    if (!Number.isFinite(v)) continue;
    n++;
    s += v;
    s2 += v * v;
  }
  if (n === 0) return { mean: 0, sd: 1 };
  const mean = s / n;
  const sd = Math.sqrt(Math.max(s2 / n - mean * mean, 0));
  return { mean, sd: sd > 1e-9 ? sd : 1 };
}

/** Normalisation constants from the training recordings (each AudioFeatures = one episode). */
export function fitNormalization(all: readonly AudioFeatures[]): FeatureNormalization {
  const dbs: number[] = [];
  for (const f of all) for (const e of f.energyDb) if (e > -200) dbs.push(e);
  dbs.sort((a, b) => a - b);
  const energyFloorDb = dbs.length > 0 ? dbs[Math.floor(0.01 * (dbs.length - 1))] : 0;
  const raws = all.map((f) => raw(f, energyFloorDb));
  const flat = (pick: (r: Raw) => Float64Array) => raws.flatMap((r) => Array.from(pick(r)));
  const p = meanSd(flat((r) => r.log2f0));
  const e = meanSd(flat((r) => r.energy));
  const dp = meanSd(flat((r) => r.dLog2f0));
  const de = meanSd(flat((r) => r.dEnergy));
  const v = meanSd(all.flatMap((f) => Array.from(f.pitchHz, (x) => (x > 0 ? 1 : 0))));
  return {
    names: [...CONTEXT_FEATURE_NAMES],
    log2f0Mean: p.mean,
    log2f0Sd: p.sd,
    energyFloorDb,
    energyMean: e.mean,
    energySd: e.sd,
    dLog2f0Sd: dp.sd,
    dEnergySd: de.sd,
    voicedMean: v.mean,
    voicedSd: v.sd,
    clip: CLIP,
  };
}

function clip(z: number, c: number): number {
  return z > c ? c : Math.max(z, -c);
}

// Scratch for contextFeatures' raw log2 F0 and floored energy (synchronous, so one pair per realm).
let scratchLog2f0 = new Float64Array(0);
let scratchEnergy = new Float64Array(0);

/**
 * phi for motion frames [start, end) of a recording (T*D row-major, T = end - start). Frames beyond the
 * features' length get the neutral vector. The raw values and deltas are raw()'s, computed in one pass
 * over scratch arrays (the same operations, so the same bits); the constants are read into locals once
 * (a bundle's parsed normalization object is a slow property lookup per frame).
 */
export function contextFeatures(
  f: AudioFeatures,
  norm: FeatureNormalization,
  start = 0,
  end = f.pitchHz.length,
): Float64Array {
  const D = CONTEXT_DIM;
  const T = Math.max(0, end - start);
  const out = new Float64Array(T * D);
  const pitch = f.pitchHz;
  const energy = f.energyDb;
  const n = pitch.length;
  const from = Math.max(0, Math.min(n, start));
  const to = Math.max(0, Math.min(n, end));
  // raw()'s window: [a, b), the frames' deltas reading up to 2 frames beyond.
  const a = Math.max(0, from - 2);
  const b = Math.min(n, to + 2);
  const m = Math.max(0, b - a);
  if (scratchLog2f0.length < m) {
    scratchLog2f0 = new Float64Array(m);
    scratchEnergy = new Float64Array(m);
  }
  const L = scratchLog2f0;
  const E = scratchEnergy;
  const floor = norm.energyFloorDb;
  for (let t = 0; t < m; t++) {
    const p = pitch[a + t];
    L[t] = p > 0 ? Math.log2(p) : Number.NaN;
    const e = energy[a + t];
    E[t] = Number.isFinite(e) ? Math.max(e, floor) : floor;
  }
  const last = m - 1;
  const c = norm.clip;
  const { log2f0Mean, log2f0Sd, energyMean, energySd, dLog2f0Sd, dEnergySd } = norm;
  const zVoiced = clip((1 - norm.voicedMean) / norm.voicedSd, c);
  const zUnvoiced = clip((0 - norm.voicedMean) / norm.voicedSd, c);
  // Frames whose delta window is cut inside the recording (raw()): k - 2 < a (a > 0) or k + 2 >= b (b < n).
  const cutBelow = a > 0 ? a + 2 : Number.NEGATIVE_INFINITY;
  const cutFrom = b < n ? b - 2 : Number.POSITIVE_INFINITY;
  for (let t = 0; t < T; t++) {
    const k = start + t;
    const o = t * D;
    out[o] = 1;
    if (k < 0 || k >= n) continue;
    const i = k - a;
    const voiced = pitch[k] > 0;
    out[o + 1] = voiced ? clip((L[i] - log2f0Mean) / log2f0Sd, c) : 0;
    out[o + 2] = clip((E[i] - energyMean) / energySd, c);
    const cut = k < cutBelow || k >= cutFrom;
    const dL = cut ? Number.NaN : deltaAt(L, i, last);
    const dE = cut ? Number.NaN : deltaAt(E, i, last);
    out[o + 3] = Number.isFinite(dL) ? clip(dL / dLog2f0Sd, c) : 0;
    out[o + 4] = clip(dE / dEnergySd, c);
    out[o + 5] = voiced ? zVoiced : zUnvoiced;
  }
  return out;
}

/** delta() over x[0 .. last] of a longer scratch array. */
function deltaAt(x: Float64Array, t: number, last: number): number {
  const p1 = x[Math.min(t + 1, last)];
  const m1 = x[Math.max(t - 1, 0)];
  const p2 = x[Math.min(t + 2, last)];
  const m2 = x[Math.max(t - 2, 0)];
  return (p1 - m1 + 2 * (p2 - m2)) / 10;
}

/** The average context [1, 0, ..., 0] for T frames (text-only synthesis). */
export function neutralContext(T: number, D = CONTEXT_DIM): Float64Array {
  const out = new Float64Array(T * D);
  for (let t = 0; t < T; t++) out[t * D] = 1;
  return out;
}

/**
 * phi delayed by `lag` frames: row t is the context of frame t - lag, the neutral vector before the
 * recording starts. Carried bundles drive the transition into frame t with the audio `lag` frames earlier
 * (bundle features.lagFrames, estimated from the training data as the delay from the energy to the torso's
 * response, train-carried.ts): the body answers a laugh pulse after an electromechanical delay, and a
 * transition that sees the pulse only when it arrives cannot time the jolt that follows it.
 */
export function delayContext(phi: Float64Array, lag: number, D = CONTEXT_DIM): Float64Array {
  if (lag === 0) return phi;
  const T = phi.length / D;
  const out = new Float64Array(phi.length);
  for (let t = 0; t < T; t++) {
    if (t < lag) out[t * D] = 1;
    else out.set(phi.subarray((t - lag) * D, (t - lag + 1) * D), t * D);
  }
  return out;
}

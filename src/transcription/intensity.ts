/**
 * Low/high intensity per phone from energy and pitch ("louder bouts have higher F0",
 * ../shared/laughter-facts.md). Each non-silent segment gets a few summary values of its energy
 * and pitch; a logistic regression with one shared weight vector and one bias per phone (i.e. a
 * learned threshold per phone on a learned loudness score) says high when P(high) > 0.5.
 * Fitted on reference segments of the training corpus by full-batch Newton steps (7 weights +
 * 12 biases, L2-regularised).
 */
import type { Intensity } from '../core/phonemes.ts';
import type { AudioFeatures } from '../core/types.ts';
import { BASE_DIM, type BaseFeatures, N_MEL } from './frame-features.ts';

export const INTENSITY_FEATURES = [
  'energyAbs',
  'energyRel',
  'energyMaxRel',
  'pitchRelRecording',
  'pitchAbs',
  'voicedShare',
  'logDuration',
  'energyRelVoiced',
  'spectralTilt',
] as const;

/**
 * The features that do not change with the recording's gain (all but energyAbs) nor with the
 * speaker's voice (all but pitchAbs): what real recordings, made at any level, can be judged on.
 * spectralTilt is level-invariant too but left out: the simulator does not tie brightness to
 * effort, and the channel augmentation's filters move it more than intensity does.
 */
export const LEVEL_INVARIANT_INTENSITY_FEATURES = [
  'energyRel',
  'energyMaxRel',
  'energyRelVoiced',
  'pitchRelRecording',
  'voicedShare',
  'logDuration',
] as const;

export interface IntensityModel {
  /** Names of the features used (a subset of INTENSITY_FEATURES, in that order). */
  features: string[];
  mean: number[];
  sd: number[];
  weights: number[];
  /** Per class bias (index = class index); the threshold of that phone on the score. */
  bias: number[];
}

/** Recording-level context the segment features are relative to. */
export interface IntensityContext {
  acoustic: AudioFeatures;
  referenceDb: number;
  /** Median voiced F0 of the whole recording (Hz), NaN when nothing is voiced. */
  medianF0: number;
  /** dB added to the absolute energy (calibration of a recording's level). */
  gainDb: number;
  /**
   * Median energy (dB) of the recording's voiced frames (of its frames within 30 dB of the
   * reference when none is voiced): the level of its own voice, whatever the gain.
   */
  voicedMedianDb: number;
  /** Mel levels (frame-major, `melStride` values a frame, the first N bands used), optional. */
  mel?: { data: Float32Array; stride: number; bands: number };
}

const medianOf = (v: number[]): number => {
  if (v.length === 0) return Number.NaN;
  const s = [...v].sort((a, b) => a - b);
  return s[Math.floor(s.length / 2)];
};

export function intensityContext(
  acoustic: AudioFeatures,
  referenceDb: number,
  gainDb = 0,
  mel?: IntensityContext['mel'],
): IntensityContext {
  const { pitchHz, energyDb } = acoustic;
  const f0: number[] = [];
  const ev: number[] = [];
  const eLoud: number[] = [];
  for (let k = 0; k < pitchHz.length; k++) {
    const e = energyDb[k];
    if (Number.isFinite(pitchHz[k]) && pitchHz[k] > 0) {
      f0.push(pitchHz[k]);
      if (Number.isFinite(e)) ev.push(e);
    }
    if (Number.isFinite(e) && e > referenceDb - 30) eLoud.push(e);
  }
  const vm = medianOf(ev.length >= 5 ? ev : eLoud);
  return {
    acoustic,
    referenceDb,
    medianF0: medianOf(f0),
    gainDb,
    voicedMedianDb: Number.isFinite(vm) ? vm : referenceDb,
    mel,
  };
}

/** The context of a recording's frame features (mel levels included, for spectralTilt). */
export function intensityContextOf(f: BaseFeatures, gainDb = 0): IntensityContext {
  return intensityContext(f.acoustic, f.referenceDb, gainDb, {
    data: f.data,
    stride: BASE_DIM,
    bands: N_MEL,
  });
}

/** All INTENSITY_FEATURES of the frames [start, end) (clamped to the recording). */
export function segmentIntensityFeatures(ctx: IntensityContext, start: number, end: number): number[] {
  const { energyDb, pitchHz } = ctx.acoustic;
  const n = energyDb.length;
  const a = Math.max(0, Math.min(n - 1, start));
  const b = Math.max(a + 1, Math.min(n, end));
  let eSum = 0;
  let eMax = -120;
  let lpSum = 0;
  let nv = 0;
  for (let k = a; k < b; k++) {
    const e = Number.isFinite(energyDb[k]) ? Math.max(energyDb[k], 0) : 0;
    eSum += e;
    eMax = Math.max(eMax, e);
    const f = pitchHz[k];
    if (Number.isFinite(f) && f > 0) {
      lpSum += Math.log2(f);
      nv++;
    }
  }
  const m = b - a;
  const eMean = n > 0 ? eSum / m : 0;
  // Spectral balance: upper half of the mel bands minus the lower half (louder voices are
  // brighter; a gain change does not move it).
  let tilt = Number.NaN;
  if (ctx.mel) {
    const { data, stride, bands } = ctx.mel;
    const h = bands >> 1;
    const nm = data.length / stride;
    let s = 0;
    let c = 0;
    for (let k = a; k < Math.min(b, nm); k++) {
      let lo = 0;
      let hi = 0;
      for (let j = 0; j < h; j++) lo += data[k * stride + j];
      for (let j = h; j < bands; j++) hi += data[k * stride + j];
      s += hi / (bands - h) - lo / h;
      c++;
    }
    tilt = c > 0 ? s / c : Number.NaN;
  }
  const meanLp = nv > 0 ? lpSum / nv : Number.NaN;
  const recLp = Number.isFinite(ctx.medianF0) ? Math.log2(ctx.medianF0) : Number.NaN;
  return [
    (eMean + ctx.gainDb) / 10,
    (eMean - ctx.referenceDb) / 10,
    (eMax - ctx.referenceDb) / 10,
    nv > 0 && Number.isFinite(recLp) ? meanLp - recLp : 0,
    nv > 0 ? meanLp - Math.log2(300) : 0,
    m > 0 ? nv / m : 0,
    Math.log(Math.max(1, end - start)),
    (eMean - ctx.voicedMedianDb) / 10,
    tilt / 10,
  ];
}

function select(all: number[], idx: number[]): number[] {
  return idx.map((i) => all[i]);
}

export interface IntensitySample {
  /** All INTENSITY_FEATURES. */
  x: number[];
  label: number;
  high: boolean;
}

/** Fits the model on reference segments; `features` chooses the subset of INTENSITY_FEATURES. */
export function fitIntensityModel(
  samples: IntensitySample[],
  nClasses: number,
  features: readonly string[] = INTENSITY_FEATURES,
  l2 = 1e-2,
): IntensityModel {
  const idx = features.map((f) => {
    const i = (INTENSITY_FEATURES as readonly string[]).indexOf(f);
    if (i < 0) throw new RangeError(`unknown intensity feature ${f}`);
    return i;
  });
  const F = idx.length;
  const mean = new Array<number>(F).fill(0);
  const sd = new Array<number>(F).fill(0);
  for (const s of samples) {
    const v = select(s.x, idx);
    for (let f = 0; f < F; f++) mean[f] += v[f] / samples.length;
  }
  for (const s of samples) {
    const v = select(s.x, idx);
    for (let f = 0; f < F; f++) sd[f] += (v[f] - mean[f]) ** 2 / samples.length;
  }
  for (let f = 0; f < F; f++) sd[f] = Math.sqrt(sd[f]) || 1;
  // Parameters: F weights then nClasses biases.
  const P = F + nClasses;
  const theta = new Float64Array(P);
  const rows = samples.map((s) => ({
    z: select(s.x, idx).map((v, f) => (v - mean[f]) / sd[f]),
    c: s.label,
    y: s.high ? 1 : 0,
  }));
  for (let iter = 0; iter < 30; iter++) {
    const g = new Float64Array(P);
    const H = Array.from({ length: P }, () => new Float64Array(P));
    for (const r of rows) {
      let s = theta[F + r.c];
      for (let f = 0; f < F; f++) s += theta[f] * r.z[f];
      const p = 1 / (1 + Math.exp(-s));
      const q = p * (1 - p);
      const phi = (j: number): number => (j < F ? r.z[j] : j - F === r.c ? 1 : 0);
      const nz: number[] = [];
      for (let f = 0; f < F; f++) nz.push(f);
      nz.push(F + r.c);
      for (const a of nz) {
        g[a] += (p - r.y) * phi(a);
        for (const b of nz) H[a][b] += q * phi(a) * phi(b);
      }
    }
    for (let a = 0; a < P; a++) {
      g[a] += l2 * theta[a];
      H[a][a] += l2 + 1e-9;
    }
    const step = solve(H, g);
    let maxStep = 0;
    for (let a = 0; a < P; a++) {
      theta[a] -= step[a];
      maxStep = Math.max(maxStep, Math.abs(step[a]));
    }
    if (maxStep < 1e-8) break;
  }
  return {
    features: [...features],
    mean,
    sd,
    weights: Array.from(theta.subarray(0, F)),
    bias: Array.from(theta.subarray(F)),
  };
}

/** Gaussian elimination with partial pivoting (small dense systems). */
function solve(A: Float64Array[], b: Float64Array): Float64Array {
  const n = b.length;
  const M = A.map((row, i) => {
    const r = new Float64Array(n + 1);
    r.set(row);
    r[n] = b[i];
    return r;
  });
  for (let c = 0; c < n; c++) {
    let p = c;
    for (let r = c + 1; r < n; r++) if (Math.abs(M[r][c]) > Math.abs(M[p][c])) p = r;
    [M[c], M[p]] = [M[p], M[c]];
    const d = M[c][c] || 1e-12;
    for (let r = c + 1; r < n; r++) {
      const f = M[r][c] / d;
      if (f === 0) continue;
      for (let k = c; k <= n; k++) M[r][k] -= f * M[c][k];
    }
  }
  const x = new Float64Array(n);
  for (let r = n - 1; r >= 0; r--) {
    let s = M[r][n];
    for (let k = r + 1; k < n; k++) s -= M[r][k] * x[k];
    x[r] = s / (M[r][r] || 1e-12);
  }
  return x;
}

/** P(high); a feature that could not be measured (NaN, e.g. no spectrum) counts as the mean. */
function highProbability(model: IntensityModel, allFeatures: number[], label: number): number {
  const idx = model.features.map((f) => (INTENSITY_FEATURES as readonly string[]).indexOf(f));
  let s = model.bias[label] ?? 0;
  idx.forEach((i, f) => {
    const v = allFeatures[i];
    if (Number.isFinite(v)) s += model.weights[f] * ((v - model.mean[f]) / model.sd[f]);
  });
  return 1 / (1 + Math.exp(-s));
}

export function predictIntensity(model: IntensityModel, allFeatures: number[], label: number): Intensity {
  return highProbability(model, allFeatures, label) > 0.5 ? 'high' : 'low';
}

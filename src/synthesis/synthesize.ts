/**
 * Synthesis (paper section 3, "Animation Synthesis"): each phone segment is generated independently by its
 * (phoneme, intensity) generator: draw a state path from the transition probabilities (TPLHMM / CTPLHMM:
 * altered frame by frame by the audio context phi_t), then output the state means ('means', the paper) or a
 * continuous curve through them ('smooth', smooth-curve.ts). The models generate the shake; the output adds
 * the generators' mean posture, smoothed across phone boundaries (posture.ts explains the split). To avoid jumps at phone boundaries, every
 * segment after the first starts, in each stream, from the state whose mean is nearest the previous
 * segment's last value. Gaps between phones are filled with the silence generator.
 * Deterministic for a seed: one Rng forked per segment.
 */
import { FormatError } from '../core/errors.ts';
import { generatorKey } from '../core/phonemes.ts';
import { Rng } from '../core/prng.ts';
import { FPS, N_STREAMS } from '../core/streams.ts';
import type { AudioFeatures, Motion, PhoneSegment } from '../core/types.ts';
import { type Bundle, MODEL_TYPES, type ModelType, resolveGenerator } from '../models/bundle.ts';
import { contextFeatures } from '../models/context-features.ts';
import { type CoupledModel, compileCoupledModel, sampleCoupledStates } from '../models/coupled-tplhmm.ts';
import type { LhmmParams, TplhmmParams } from '../models/model-types.ts';
import { postureLowPass } from '../models/posture.ts';
import { smoothStateMeans } from './smooth-curve.ts';

export interface SynthesisInput {
  phones: PhoneSegment[];
  /** Pitch and energy at the bundle's fps; without them every phone uses the average context (LHMM-like). */
  features?: AudioFeatures;
}

export interface SynthesisOptions {
  model: ModelType;
  seed: number;
  output?: 'means' | 'smooth';
}

export interface SynthesisDetail extends Motion {
  /** states[c][t]: the sampled state of stream c at frame t. */
  states: Int32Array[];
  /** The piecewise-constant state-mean (shake) curves. */
  means: Float64Array[];
  /** The smoothed posture track added to the shake (streams = posture + means or its smooth curve). */
  posture: Float64Array[];
  /** Frame bounds and generator of each synthesized segment (including silence gap fillers). */
  segments: { key: string; model: string; start: number; end: number }[];
}

const coupledCache = new WeakMap<object, CoupledModel>();
function compiledCoupled(p: object): CoupledModel {
  let m = coupledCache.get(p);
  if (!m) {
    m = compileCoupledModel(p as never);
    coupledCache.set(p, m);
  }
  return m;
}

function nearestState(chain: { means: number[] }, value: number): number {
  let best = 0;
  for (let j = 1; j < chain.means.length; j++)
    if (Math.abs(chain.means[j] - value) < Math.abs(chain.means[best] - value)) best = j;
  return best;
}

/** A chain in flat typed arrays for the per-frame sampler (compiled once per bundle object). */
interface FlatChain {
  off: Int32Array;
  tgt: Int32Array;
  /** LHMM: A per edge; TPLHMM: W per edge, D weights each. */
  w: Float64Array;
  D: number;
  pi: Float64Array;
}
const flatCache = new WeakMap<object, FlatChain>();
function flatChain(chain: LhmmParams | TplhmmParams, kind: 'lhmm' | 'tplhmm'): FlatChain {
  let f = flatCache.get(chain);
  if (f) return f;
  const N = chain.nStates;
  const off = new Int32Array(N + 1);
  for (let i = 0; i < N; i++) off[i + 1] = off[i] + chain.succ[i].length;
  const tgt = Int32Array.from(chain.succ.flat());
  const D = kind === 'lhmm' ? 1 : (chain as TplhmmParams).featureDim;
  const w = new Float64Array(off[N] * D);
  for (let i = 0; i < N; i++)
    for (let k = 0; k < chain.succ[i].length; k++) {
      const e = off[i] + k;
      if (kind === 'lhmm') w[e] = (chain as LhmmParams).A[i][k];
      else for (let d = 0; d < D; d++) w[e * D + d] = (chain as TplhmmParams).W[i][k][d];
    }
  f = { off, tgt, w, D, pi: Float64Array.from(chain.pi) };
  flatCache.set(chain, f);
  return f;
}

/**
 * One stream's path for T frames: LHMM (constant rows) or TPLHMM (the row of the current state from phi_t,
 * paper eq. 1). One rng.next() per frame after the first.
 */
function sampleChain(
  chain: LhmmParams | TplhmmParams,
  kind: 'lhmm' | 'tplhmm',
  phi: Float64Array | null,
  T: number,
  rng: Rng,
  init: number | null,
  out: Int32Array,
  offset: number,
): void {
  if (T === 0) return;
  const { off, tgt, w, D, pi } = flatChain(chain, kind);
  out[offset] = init ?? rng.categorical(pi);
  const p = new Float64Array(8);
  for (let t = 1; t < T; t++) {
    const i = out[offset + t - 1];
    const e0 = off[i];
    const K = off[i + 1] - e0;
    let z = 0;
    if (kind === 'lhmm') {
      for (let k = 0; k < K; k++) z += p[k] = w[e0 + k];
    } else {
      let mx = Number.NEGATIVE_INFINITY;
      const po = t * D;
      for (let k = 0; k < K; k++) {
        const wo = (e0 + k) * D;
        let a = w[wo];
        if (phi) for (let d = 1; d < D; d++) a += w[wo + d] * phi[po + d];
        p[k] = a;
        if (a > mx) mx = a;
      }
      for (let k = 0; k < K; k++) z += p[k] = Math.exp(p[k] - mx);
    }
    let r = rng.next() * z;
    let k = 0;
    for (; k < K - 1; k++) {
      r -= p[k];
      if (r < 0) break;
    }
    out[offset + t] = tgt[e0 + k];
  }
}

/** Phone list -> contiguous generator segments on the frame grid (gaps become silence). */
export function planSegments(
  phones: readonly PhoneSegment[],
  fps: number,
): { key: string; a: number; b: number }[] {
  const sorted = [...phones].sort((x, y) => x.start - y.start);
  const out: { key: string; a: number; b: number }[] = [];
  let cursor = 0;
  for (const [n, p] of sorted.entries()) {
    if (!(p.end >= p.start) || !Number.isFinite(p.start) || !Number.isFinite(p.end))
      throw new FormatError('phones', `[${n}]`, 'finite start <= end', `${p.start}..${p.end}`);
    const a = Math.max(cursor, Math.round(p.start * fps));
    const b = Math.round(p.end * fps);
    if (a > cursor) out.push({ key: 'sil', a: cursor, b: a });
    if (b > a) out.push({ key: generatorKey(p.label, p.intensity), a, b });
    cursor = Math.max(cursor, b);
  }
  return out;
}

export function synthesizeDetailed(
  bundle: Bundle,
  input: SynthesisInput,
  options: SynthesisOptions,
): SynthesisDetail {
  const fps = bundle.fps ?? FPS;
  const output = options.output ?? 'smooth';
  if (!(MODEL_TYPES as readonly string[]).includes(options.model))
    throw new FormatError('options', 'model', MODEL_TYPES.join(' | '), String(options.model));
  if (output !== 'means' && output !== 'smooth')
    throw new FormatError('options', 'output', "'means' | 'smooth'", String(output));
  if (!Number.isFinite(options.seed))
    throw new FormatError('options', 'seed', 'a finite number', String(options.seed));
  if (input.features && input.features.fps !== fps)
    throw new FormatError('features', 'fps', `${fps} (the bundle's frame rate)`, String(input.features.fps));
  const plan = planSegments(input.phones, fps);
  const T = plan.length > 0 ? plan[plan.length - 1].b : 0;
  const states = Array.from({ length: N_STREAMS }, () => new Int32Array(T));
  const means = Array.from({ length: N_STREAMS }, () => new Float64Array(T));
  const postureSteps = Array.from({ length: N_STREAMS }, () => new Float64Array(T));
  const root = new Rng(options.seed);
  const D = bundle.features.names.length;
  const segments: SynthesisDetail['segments'] = [];
  for (const [s, seg] of plan.entries()) {
    const { entry } = resolveGenerator(bundle, seg.key);
    const len = seg.b - seg.a;
    const rng = root.fork(`segment:${s}`);
    const phi = input.features
      ? contextFeatures(input.features, bundle.features.normalization, seg.a, seg.b)
      : null;
    // Start states: nearest to where the previous segment ended (no jump), else from pi.
    const init: number[] | null =
      seg.a > 0 ? Array.from({ length: N_STREAMS }, (_, c) => means[c][seg.a - 1]) : null;
    for (let c = 0; c < N_STREAMS; c++) postureSteps[c].fill(entry.posture?.[c] ?? 0, seg.a, seg.b);
    let model: ModelType = options.model;
    if (model === 'ctplhmm' && !entry.ctplhmm) model = 'tplhmm';
    if (model === 'ctplhmm') {
      const ct = entry.ctplhmm!;
      const initStates = init ? Int32Array.from(ct.chains, (ch, c) => nearestState(ch, init[c])) : undefined;
      const rows = phi ? Array.from({ length: len }, (_, t) => phi.subarray(t * D, (t + 1) * D)) : null;
      const path = sampleCoupledStates(compiledCoupled(ct), rows, len, rng, initStates);
      for (let c = 0; c < N_STREAMS; c++) {
        states[c].set(path[c], seg.a);
        for (let t = 0; t < len; t++) means[c][seg.a + t] = ct.chains[c].means[path[c][t]];
      }
    } else {
      const chains = model === 'lhmm' ? entry.lhmm!.chains : entry.tplhmm!.chains;
      for (let c = 0; c < N_STREAMS; c++) {
        const ch = chains[c];
        const start = init ? nearestState(ch, init[c]) : null;
        sampleChain(ch, model as 'lhmm' | 'tplhmm', phi, len, rng.fork(c), start, states[c], seg.a);
        for (let t = 0; t < len; t++) means[c][seg.a + t] = ch.means[states[c][seg.a + t]];
      }
    }
    segments.push({ key: seg.key, model, start: seg.a, end: seg.b });
  }
  // Posture: each generator's mean posture, as steps at phone boundaries smoothed by the same moving
  // average that separated posture from shake in training (posture.ts), so it never jumps.
  const posture = postureSteps.map((p) => postureLowPass(p, bundle.postureWindow));
  const streams = means.map((m, c) => {
    const shake = output === 'means' ? m : smoothStateMeans(m);
    const out = new Float64Array(T);
    for (let t = 0; t < T; t++) out[t] = posture[c][t] + shake[t];
    return out;
  });
  return { fps, streams, states, means, posture, segments };
}

/** The 6 angle curves (degrees) at the bundle's fps for a phone sequence (+ optional audio features). */
export function synthesize(bundle: Bundle, input: SynthesisInput, options: SynthesisOptions): Motion {
  const d = synthesizeDetailed(bundle, input, options);
  return { fps: d.fps, streams: d.streams };
}

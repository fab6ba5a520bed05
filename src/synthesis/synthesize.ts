/**
 * Synthesis (paper section 3, "Animation Synthesis"): each phone segment is generated independently by its
 * (phoneme, intensity) generator: draw a state path from the transition probabilities (TPLHMM / CTPLHMM:
 * altered frame by frame by the audio context phi_t), then output the state means ('means', the paper) or a
 * continuous, low-passed curve through them ('smooth', smooth-curve.ts). The models generate the shake; the output adds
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
import { CONTEXT_DIM, contextFeatures } from '../models/context-features.ts';
import { type AncestralSampler, ancestralPathInto } from '../models/coupled/ancestral.ts';
import { ancestralSampler } from '../models/coupled/ancestral.ts';
import { compileCoupledModel } from '../models/coupled-tplhmm.ts';
import type { CtplhmmParams, LhmmParams, TplhmmParams } from '../models/model-types.ts';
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
  /**
   * Gain on the motion around the rest pose (the silence generator's posture): 1 = as trained, 0 = still,
   * 2 = twice the excursion. Scales shake and posture changes alike, so rhythm and couplings are kept.
   */
  expressiveness?: number;
}

/** The bounds of `expressiveness`: beyond 4x the angles leave any plausible range. */
export const EXPRESSIVENESS_RANGE = [0, 4] as const;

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

/** A generator's chains compiled once per model object (WeakMap caches below): flat typed arrays. */
interface FlatChain {
  N: number;
  off: Int32Array;
  tgt: Int32Array;
  /** LHMM: A per edge; TPLHMM: W per edge, D weights each. */
  w: Float64Array;
  D: number;
  /**
   * Constant rows: LHMM A, TPLHMM without features exp(W_e[0] - row max); their sums in successor order.
   * The same numbers, in the same order, as the per-frame computation, so precomputing them keeps the bits.
   */
  constW: Float64Array;
  constSum: Float64Array;
  pi: Float64Array;
  means: Float64Array;
  maxDeg: number;
}

function flatChain(chain: LhmmParams | TplhmmParams, kind: 'lhmm' | 'tplhmm'): FlatChain {
  const N = chain.nStates;
  const off = new Int32Array(N + 1);
  for (let i = 0; i < N; i++) off[i + 1] = off[i] + chain.succ[i].length;
  const tgt = Int32Array.from(chain.succ.flat());
  const D = kind === 'lhmm' ? 1 : (chain as TplhmmParams).featureDim;
  const w = new Float64Array(off[N] * D);
  const constW = new Float64Array(off[N]);
  const constSum = new Float64Array(N);
  for (let i = 0; i < N; i++)
    for (let k = 0; k < chain.succ[i].length; k++) {
      const e = off[i] + k;
      if (kind === 'lhmm') w[e] = constW[e] = (chain as LhmmParams).A[i][k];
      else for (let d = 0; d < D; d++) w[e * D + d] = (chain as TplhmmParams).W[i][k][d];
    }
  let maxDeg = 0;
  for (let i = 0; i < N; i++) {
    const e0 = off[i];
    const e1 = off[i + 1];
    maxDeg = Math.max(maxDeg, e1 - e0);
    if (kind === 'tplhmm') {
      let mx = Number.NEGATIVE_INFINITY;
      for (let e = e0; e < e1; e++) if (w[e * D] > mx) mx = w[e * D];
      for (let e = e0; e < e1; e++) {
        const x = w[e * D] - mx;
        constW[e] = x === 0 ? 1 : Math.exp(x);
      }
    }
    for (let e = e0; e < e1; e++) constSum[i] += constW[e];
  }
  return {
    N,
    off,
    tgt,
    w,
    D,
    constW,
    constSum,
    maxDeg,
    pi: Float64Array.from(chain.pi),
    means: Float64Array.from(chain.means),
  };
}

interface CompiledCoupled {
  sampler: AncestralSampler;
  means: Float64Array[];
}

const chainsCache = new WeakMap<object, FlatChain[]>();
function compiledChains(
  model: { chains: (LhmmParams | TplhmmParams)[] },
  kind: 'lhmm' | 'tplhmm',
): FlatChain[] {
  let f = chainsCache.get(model);
  if (!f) {
    f = model.chains.map((ch) => flatChain(ch, kind));
    chainsCache.set(model, f);
  }
  return f;
}

const coupledCache = new WeakMap<object, CompiledCoupled>();
function compiledCoupled(p: CtplhmmParams): CompiledCoupled {
  let m = coupledCache.get(p);
  if (!m) {
    m = {
      sampler: ancestralSampler(compileCoupledModel(p).structure),
      means: p.chains.map((ch) => Float64Array.from(ch.means)),
    };
    coupledCache.set(p, m);
  }
  return m;
}

/**
 * The start state of a segment: the state whose mean is nearest the previous segment's last value. A
 * loop template emits most intervals twice, once on the way up and once on the way down (mid -> high ->
 * mid -> low), so the nearest mean is often a tie; it is broken by the direction the motion was moving
 * (`dir`, the sign of its last change), so the shake carries on through the boundary. Taking the first
 * of the tied states always restarted the rising branch: across short phones the motion then kept
 * climbing back to the upper states and the shake lost about half its amplitude.
 */
export function nearestState(means: Float64Array, value: number, dir: number): number {
  const n = means.length;
  let best = 0;
  for (let j = 1; j < n; j++) if (Math.abs(means[j] - value) < Math.abs(means[best] - value)) best = j;
  if (dir === 0) return best;
  const d = Math.abs(means[best] - value);
  for (let j = 0; j < n; j++)
    if (Math.abs(means[j] - value) === d && Math.sign(means[(j + 1) % n] - means[j]) === dir) return j;
  return best;
}

/** The sign of the last change of `x` before frame `end` (0 if it has not moved). */
function lastDirection(x: Float64Array, end: number): number {
  const v = x[end - 1];
  for (let t = end - 2; t >= 0; t--) if (x[t] !== v) return Math.sign(v - x[t]);
  return 0;
}

let scratchP = new Float64Array(8);

/**
 * One stream's path for frames [a, a + T) of `out`: LHMM (constant rows) or TPLHMM (the row of the current
 * state from phi_t, paper eq. 1; phi row-major with `stride` values per frame of the whole input, null =
 * bias only). The first state is `init` or drawn from pi; then one rng.next() per frame.
 */
function sampleChain(
  f: FlatChain,
  kind: 'lhmm' | 'tplhmm',
  phi: Float64Array | null,
  stride: number,
  T: number,
  rng: Rng,
  init: number | null,
  out: Int32Array,
  a: number,
): void {
  if (T === 0) return;
  const { off, tgt, w, D, constW, constSum } = f;
  out[a] = init ?? rng.categorical(f.pi);
  if (kind === 'lhmm' || !phi) {
    for (let t = 1; t < T; t++) {
      const i = out[a + t - 1];
      const e0 = off[i];
      const K = off[i + 1] - e0;
      let r = rng.next() * constSum[i];
      let k = 0;
      for (; k < K - 1; k++) {
        r -= constW[e0 + k];
        if (r < 0) break;
      }
      out[a + t] = tgt[e0 + k];
    }
    return;
  }
  if (scratchP.length < f.maxDeg) scratchP = new Float64Array(f.maxDeg);
  const p = scratchP;
  for (let t = 1; t < T; t++) {
    const i = out[a + t - 1];
    const e0 = off[i];
    const K = off[i + 1] - e0;
    let mx = Number.NEGATIVE_INFINITY;
    const po = (a + t) * stride;
    for (let k = 0; k < K; k++) {
      const wo = (e0 + k) * D;
      let v = w[wo];
      // Unrolled for the project's 6 features: the same additions in the same order.
      if (D === 6) {
        v += w[wo + 1] * phi[po + 1];
        v += w[wo + 2] * phi[po + 2];
        v += w[wo + 3] * phi[po + 3];
        v += w[wo + 4] * phi[po + 4];
        v += w[wo + 5] * phi[po + 5];
      } else for (let d = 1; d < D; d++) v += w[wo + d] * phi[po + d];
      p[k] = v;
      if (v > mx) mx = v;
    }
    // exp(0) is exactly 1: the largest logit needs no Math.exp (same bits, fewer calls).
    let z = 0;
    for (let k = 0; k < K; k++) {
      const x = p[k] - mx;
      const e = x === 0 ? 1 : Math.exp(x);
      p[k] = e;
      z += e;
    }
    let r = rng.next() * z;
    let k = 0;
    for (; k < K - 1; k++) {
      r -= p[k];
      if (r < 0) break;
    }
    out[a + t] = tgt[e0 + k];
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
  const gain = options.expressiveness ?? 1;
  if (!(gain >= EXPRESSIVENESS_RANGE[0] && gain <= EXPRESSIVENESS_RANGE[1]))
    throw new FormatError(
      'options',
      'expressiveness',
      `a number in [${EXPRESSIVENESS_RANGE.join(', ')}]`,
      String(gain),
    );
  if (input.features && input.features.fps !== fps)
    throw new FormatError('features', 'fps', `${fps} (the bundle's frame rate)`, String(input.features.fps));
  const plan = planSegments(input.phones, fps);
  const T = plan.length > 0 ? plan[plan.length - 1].b : 0;
  const states = Array.from({ length: N_STREAMS }, () => new Int32Array(T));
  const means = Array.from({ length: N_STREAMS }, () => new Float64Array(T));
  const postureSteps = Array.from({ length: N_STREAMS }, () => new Float64Array(T));
  const root = new Rng(options.seed);
  // phi for the whole input at once (row-major, CONTEXT_DIM per frame): the same values frame by frame
  // as per segment (context-features.ts reads its deltas from the recording, not the segment). LHMM
  // ignores it.
  const phi =
    input.features && options.model !== 'lhmm'
      ? contextFeatures(input.features, bundle.features.normalization, 0, T)
      : null;
  const stride = CONTEXT_DIM;
  const init = new Int32Array(N_STREAMS);
  const segments: SynthesisDetail['segments'] = [];
  for (let s = 0; s < plan.length; s++) {
    const seg = plan[s];
    const { entry } = resolveGenerator(bundle, seg.key);
    const len = seg.b - seg.a;
    const rng = root.fork(`segment:${s}`);
    // Start states: nearest to where the previous segment ended (no jump), else from pi.
    const first = seg.a === 0;
    for (let c = 0; c < N_STREAMS; c++) postureSteps[c].fill(entry.posture?.[c] ?? 0, seg.a, seg.b);
    let model: ModelType = options.model;
    if (model === 'ctplhmm' && !entry.ctplhmm) model = 'tplhmm';
    if (model === 'ctplhmm') {
      const ct = compiledCoupled(entry.ctplhmm!);
      if (!first)
        for (let c = 0; c < N_STREAMS; c++)
          init[c] = nearestState(ct.means[c], means[c][seg.a - 1], lastDirection(means[c], seg.a));
      ancestralPathInto(ct.sampler, phi, seg.a, stride, len, rng, first ? null : init, states, seg.a);
      for (let c = 0; c < N_STREAMS; c++) {
        const st = states[c];
        const mu = ct.means[c];
        const out = means[c];
        for (let t = seg.a; t < seg.b; t++) out[t] = mu[st[t]];
      }
    } else {
      const kind = model as 'lhmm' | 'tplhmm';
      const chains = compiledChains(kind === 'lhmm' ? entry.lhmm! : entry.tplhmm!, kind);
      for (let c = 0; c < N_STREAMS; c++) {
        const ch = chains[c];
        const start = first
          ? null
          : nearestState(ch.means, means[c][seg.a - 1], lastDirection(means[c], seg.a));
        sampleChain(ch, kind, phi, stride, len, rng.fork(c), start, states[c], seg.a);
        const st = states[c];
        const out = means[c];
        for (let t = seg.a; t < seg.b; t++) out[t] = ch.means[st[t]];
      }
    }
    segments.push({ key: seg.key, model, start: seg.a, end: seg.b });
  }
  // Posture: each generator's mean posture, as steps at phone boundaries smoothed by the same moving
  // average that separated posture from shake in training (posture.ts), so it never jumps.
  const posture = postureSteps.map((p) => postureLowPass(p, bundle.postureWindow));
  const streams = means.map((m, c) => {
    const out = output === 'means' ? new Float64Array(T) : smoothStateMeans(m);
    const pc = posture[c];
    if (output === 'means') for (let t = 0; t < T; t++) out[t] = pc[t] + m[t];
    else for (let t = 0; t < T; t++) out[t] = pc[t] + out[t];
    if (gain !== 1) {
      const rest = resolveGenerator(bundle, 'sil').entry.posture?.[c] ?? 0;
      for (let t = 0; t < T; t++) out[t] = rest + gain * (out[t] - rest);
    }
    return out;
  });
  return { fps, streams, states, means, posture, segments };
}

/** The 6 angle curves (degrees) at the bundle's fps for a phone sequence (+ optional audio features). */
export function synthesize(bundle: Bundle, input: SynthesisInput, options: SynthesisOptions): Motion {
  const d = synthesizeDetailed(bundle, input, options);
  return { fps: d.fps, streams: d.streams };
}

/**
 * The optimized synthesis (flat sampler tables, phi computed once per input, concatenated coupling tables,
 * scratch-buffer smoothing) against a straightforward implementation written here from the plain-JSON
 * parameters and the formulas (paper eq. 1; algorithms.md 3.3): per segment, per frame, per stream, the
 * softmax over the current state's successors, one uniform per draw by sequential subtraction, then
 * run-centre knots joined by monotone cubic Hermite pieces and the zero-phase low-pass. Same seed => the same bits, for the 3 model
 * types, both output modes, with and without audio features, on the shipped bundle and on a toy bundle
 * with strong random coupling (past the U clamp).
 */
import { existsSync, readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import { N_STREAMS } from '../../src/core/streams.ts';
import type { AudioFeatures, PhoneSegment } from '../../src/core/types.ts';
import { type Bundle, parseBundle, resolveGenerator } from '../../src/models/bundle.ts';
import { contextFeatures } from '../../src/models/context-features.ts';
import { U_LIMIT } from '../../src/models/coupled/structure.ts';
import type { CtplhmmParams, LhmmParams, TplhmmParams } from '../../src/models/model-types.ts';
import { postureLowPass } from '../../src/models/posture.ts';
import { planSegments, type SynthesisDetail, synthesizeDetailed } from '../../src/synthesis/synthesize.ts';
import { trainCarriedBundle } from '../../src/models/train-carried.ts';
import { smallBundle } from '../models/bundle-fixture.ts';
import { syntheticEpisode } from '../models/synthetic-episodes.ts';
import { randomInput } from './inputs.ts';

type Model = 'lhmm' | 'tplhmm' | 'ctplhmm';
type Output = 'means' | 'smooth';

/** Sequential-subtraction draw from unnormalized weights (what every sampler of the project does). */
function draw(weights: number[], u: number): number {
  let z = 0;
  for (const w of weights) z += w;
  let r = u * z;
  for (let k = 0; k < weights.length - 1; k++) {
    r -= weights[k];
    if (r < 0) return k;
  }
  return weights.length - 1;
}

function softmaxWeights(logits: number[]): number[] {
  const mx = Math.max(...logits);
  return logits.map((v) => Math.exp(v - mx));
}

function featureLogit(w: number[], phi: Float64Array | null, t: number, D: number): number {
  let v = w[0];
  if (phi) for (let f = 1; f < w.length; f++) v += w[f] * phi[t * D + f];
  return v;
}

/** Nearest state mean; among tied states, one whose loop successor moves the way the motion was going. */
function nearest(means: number[], value: number, history: Float64Array, end: number): number {
  const dist = means.map((m) => Math.abs(m - value));
  const d = Math.min(...dist);
  let dir = 0;
  for (let t = end - 2; t >= 0 && dir === 0; t--) dir = Math.sign(history[end - 1] - history[t]);
  const tied = means.map((_, j) => j).filter((j) => dist[j] === d);
  const along = tied.find((j) => Math.sign(means[(j + 1) % means.length] - means[j]) === dir);
  return dir !== 0 && along !== undefined ? along : tied[0];
}

function refChain(
  ch: LhmmParams | TplhmmParams,
  kind: 'lhmm' | 'tplhmm',
  phi: Float64Array | null,
  D: number,
  T: number,
  rng: Rng,
  init: number | null,
): number[] {
  const path = [init ?? rng.categorical(ch.pi)];
  for (let t = 1; t < T; t++) {
    const i = path[t - 1];
    const weights =
      kind === 'lhmm'
        ? (ch as LhmmParams).A[i]
        : softmaxWeights((ch as TplhmmParams).W[i].map((w) => featureLogit(w, phi, t, D)));
    path.push(ch.succ[i][draw(weights, rng.next())]);
  }
  return path;
}

function refCoupled(
  ct: CtplhmmParams,
  phi: Float64Array | null,
  D: number,
  T: number,
  rng: Rng,
  init: number[] | null,
): number[][] {
  const C = ct.chains.length;
  const clampU = (u: number) => Math.max(-U_LIMIT, Math.min(U_LIMIT, u));
  let prev: number[];
  if (init) prev = init;
  else
    prev = ct.chains.map((ch) => {
      let sum = 0;
      for (const p of ch.pi) sum += p;
      return draw(
        ch.pi.map((p) => p / sum),
        rng.next() * 1, // the start draw: normalized pi, one uniform per chain
      );
    });
  const paths = prev.map((s) => [s]);
  for (let t = 1; t < T; t++) {
    const cur: number[] = [];
    for (let c = 0; c < C; c++) {
      const ch = ct.chains[c];
      const i = prev[c];
      const logits = ch.succ[i].map((j, k) => {
        let v = featureLogit(ch.W[i][k], phi, t, D);
        for (let d = 0; d < C; d++) if (d !== c) v += clampU(ct.U[c][d][prev[d]][j]);
        return v;
      });
      cur.push(ch.succ[i][draw(softmaxWeights(logits), rng.next())]);
    }
    cur.forEach((s, c) => {
      paths[c].push(s);
    });
    prev = cur;
  }
  return paths;
}

/** Run-centre knots + monotone cubic Hermite (Fritsch-Carlson), flat ends, as plainly as possible. */
function refSmooth(values: Float64Array): Float64Array {
  const n = values.length;
  const xs: number[] = [];
  const ys: number[] = [];
  let a = 0;
  for (let t = 1; t <= n; t++)
    if (t === n || values[t] !== values[a]) {
      xs.push((a + t - 1) / 2);
      ys.push(values[a]);
      a = t;
    }
  const K = xs.length;
  const out = new Float64Array(n);
  if (K === 0) return out;
  if (K === 1) return out.fill(ys[0]);
  const h = xs.slice(1).map((x, k) => x - xs[k]);
  const delta = h.map((hk, k) => (ys[k + 1] - ys[k]) / hk);
  const m = xs.map((_, k) => {
    if (k === 0 || k === K - 1 || delta[k - 1] * delta[k] <= 0) return 0;
    const w1 = 2 * h[k] + h[k - 1];
    const w2 = h[k] + 2 * h[k - 1];
    return (w1 + w2) / (w1 / delta[k - 1] + w2 / delta[k]);
  });
  for (let t = 0; t < n; t++) {
    if (t <= xs[0]) out[t] = ys[0];
    else if (t >= xs[K - 1]) out[t] = ys[K - 1];
    else {
      let k = 0;
      while (xs[k + 1] < t) k++;
      const s = (t - xs[k]) / h[k];
      const s2 = s * s;
      const s3 = s2 * s;
      out[t] =
        (2 * s3 - 3 * s2 + 1) * ys[k] +
        (s3 - 2 * s2 + s) * h[k] * m[k] +
        (-2 * s3 + 3 * s2) * ys[k + 1] +
        (s3 - s2) * h[k] * m[k + 1];
    }
  }
  return out;
}

/**
 * The smooth output's low-pass (smooth-curve.ts), written plainly: a 4th-order Butterworth at 7 Hz as two
 * RBJ biquads (Q = 1 / (2 cos(pi (2k + 1) / 8))), each section over the whole signal started at the steady
 * state of its first input, forward, then reversed and again; the signal taken about y_0 and extended by
 * its odd reflection over up to one second at each end.
 */
function refLowPass(y: Float64Array, fps: number): Float64Array {
  const n = y.length;
  if (n < 2) return Float64Array.from(y);
  const pad = Math.min(n - 1, Math.round(fps));
  const y0 = y[0];
  const x = new Float64Array(n + 2 * pad);
  for (let i = 0; i < pad; i++) {
    x[pad - 1 - i] = y0 - y[i + 1];
    x[pad + n + i] = 2 * y[n - 1] - y[n - 2 - i] - y0;
  }
  for (let i = 0; i < n; i++) x[pad + i] = y[i] - y0;
  const section = (q: number) => {
    const w0 = (2 * Math.PI * 7) / fps;
    const cos = Math.cos(w0);
    const alpha = Math.sin(w0) / (2 * q);
    const a0 = 1 + alpha;
    const b0 = (1 - cos) / 2 / a0;
    const b1 = (1 - cos) / a0;
    const a1 = (-2 * cos) / a0;
    const a2 = (1 - alpha) / a0;
    let [x1, x2, y1, y2] = [x[0], x[0], x[0], x[0]];
    for (let i = 0; i < x.length; i++) {
      const v = b0 * x[i] + b1 * x1 + b0 * x2 - a1 * y1 - a2 * y2;
      [x2, x1, y2, y1] = [x1, x[i], y1, v];
      x[i] = v;
    }
  };
  const Q = [0.541196100146197, 1.3065629648763766];
  for (const q of Q) section(q);
  x.reverse();
  for (const q of Q) section(q);
  x.reverse();
  return Float64Array.from({ length: n }, (_, i) => x[pad + i] + y0);
}

function refSynthesize(
  bundle: Bundle,
  phones: PhoneSegment[],
  features: AudioFeatures | undefined,
  model: Model,
  output: Output,
  seed: number,
): Pick<SynthesisDetail, 'streams' | 'states' | 'means' | 'posture'> {
  const phonePlan = planSegments(phones, bundle.fps);
  const T = phonePlan.length > 0 ? phonePlan[phonePlan.length - 1].b : 0;
  // A phone lag: frame t takes the key of frame t - lag (silence before), then runs of one key are segments.
  const lag = bundle.features.phoneLagFrames ?? 0;
  const frameKey = new Array<string>(T).fill('sil');
  for (const g of phonePlan) for (let t = g.a; t < g.b; t++) if (t + lag < T) frameKey[t + lag] = g.key;
  const plan: { key: string; a: number; b: number }[] = [];
  for (let t = 0; t < T; t++)
    if (t > 0 && frameKey[t] === plan[plan.length - 1].key) plan[plan.length - 1].b = t + 1;
    else plan.push({ key: frameKey[t], a: t, b: t + 1 });
  if (lag === 0) plan.splice(0, plan.length, ...phonePlan);
  const states = Array.from({ length: N_STREAMS }, () => new Int32Array(T));
  const means = Array.from({ length: N_STREAMS }, () => new Float64Array(T));
  const steps = Array.from({ length: N_STREAMS }, () => new Float64Array(T));
  const root = new Rng(seed);
  const D = bundle.features.names.length;
  // Carried bundles: a segment's draw starts from the previous segment's last state (frame a - 1).
  const carried = bundle.chainState === 'carried';
  const sway =
    carried && resolveGenerator(bundle, 'sil').entry.sway ? means.map(() => new Float64Array(T)) : null;
  const swayStates = states.map(() => new Int32Array(T));
  const rest = resolveGenerator(bundle, 'sil').entry.posture ?? [];
  plan.forEach((seg, s) => {
    const { entry } = resolveGenerator(bundle, seg.key);
    const carry = carried && seg.a > 0;
    const a0 = carry ? seg.a - 1 : seg.a;
    const len = seg.b - a0;
    const rng = root.fork(`segment:${s}`);
    // phi per segment, as the first implementation did (the optimized one computes it once per input).
    // Carried bundles read the context lagFrames earlier (the neutral vector before frame 0).
    const lag = bundle.features.lagFrames ?? 0;
    const phi =
      features && model !== 'lhmm'
        ? contextFeatures(features, bundle.features.normalization, a0 - lag, seg.b - lag)
        : null;
    for (let c = 0; c < N_STREAMS; c++) steps[c].fill(entry.posture?.[c] ?? 0, seg.a, seg.b);
    const kind: Model = model === 'ctplhmm' && !entry.ctplhmm ? 'tplhmm' : model;
    const chains =
      kind === 'lhmm' ? entry.lhmm!.chains : kind === 'tplhmm' ? entry.tplhmm!.chains : entry.ctplhmm!.chains;
    const init = carry
      ? chains.map((_, c) => states[c][seg.a - 1])
      : seg.a > 0
        ? chains.map((ch, c) => nearest(ch.means, means[c][seg.a - 1], means[c], seg.a))
        : null;
    const paths =
      kind === 'ctplhmm'
        ? refCoupled(entry.ctplhmm!, phi, D, len, rng, init)
        : chains.map((ch, c) => refChain(ch, kind, phi, D, len, rng.fork(c), init ? init[c] : null));
    for (let c = 0; c < N_STREAMS; c++)
      for (let t = 0; t < len; t++) {
        states[c][a0 + t] = paths[c][t];
        // Frame a - 1 (carried) keeps the previous generator's mean: that generator emitted it.
        if (a0 + t >= seg.a) means[c][a0 + t] = chains[c].means[paths[c][t]];
      }
    if (sway) {
      const sk = model === 'lhmm' ? 'lhmm' : 'tplhmm';
      const sch = entry.sway![sk].chains;
      for (let c = 0; c < N_STREAMS; c++) {
        const path = refChain(
          sch[c],
          sk,
          phi,
          D,
          len,
          rng.fork(`sway:${c}`),
          carry ? swayStates[c][seg.a - 1] : null,
        );
        for (let t = 0; t < len; t++) {
          swayStates[c][a0 + t] = path[t];
          if (a0 + t >= seg.a) sway[c][a0 + t] = sch[c].means[path[t]];
        }
      }
    }
  });
  const fps = bundle.fps;
  const posture = sway
    ? sway.map((m, c) => Float64Array.from(refLowPass(refSmooth(m), fps), (v) => v + (rest[c] ?? 0)))
    : steps.map((p) => postureLowPass(p, bundle.postureWindow));
  const streams = means.map((m, c) => {
    if (output === 'means') return Float64Array.from(m, (v, t) => posture[c][t] + v);
    // The shake and the sway as one curve through the low-pass (it is linear), then the rest pose.
    if (!sway) return Float64Array.from(refLowPass(refSmooth(m), fps), (v, t) => v + posture[c][t]);
    const swayCurve = refSmooth(sway[c]);
    const curve = Float64Array.from(refSmooth(m), (v, t) => v + swayCurve[t]);
    return Float64Array.from(refLowPass(curve, fps), (v) => v + (rest[c] ?? 0));
  });
  return { streams, states, means, posture };
}

/** Index of the first value whose bits differ (Object.is), or -1. */
function firstDifference(a: ArrayLike<number>, b: ArrayLike<number>): number {
  if (a.length !== b.length) return -2;
  for (let i = 0; i < a.length; i++) if (!Object.is(a[i], b[i])) return i;
  return -1;
}

/** The small trained bundle with strong random coupling (some beyond the clamp) and perturbed W. */
function toyBundle(): Bundle {
  const b = structuredClone(smallBundle());
  const rng = new Rng(404);
  for (const g of Object.values(b.generators)) {
    if (!g.ctplhmm) continue;
    for (const row of g.ctplhmm.U)
      for (const tab of row)
        for (const r of tab) for (let j = 0; j < r.length; j++) r[j] = rng.uniform(-15, 15);
    for (const ch of g.ctplhmm.chains)
      for (const wi of ch.W) for (const w of wi) for (let f = 0; f < w.length; f++) w[f] += rng.normal(0, 1);
    for (const ch of g.tplhmm!.chains)
      for (const wi of ch.W) for (const w of wi) for (let f = 0; f < w.length; f++) w[f] += rng.normal(0, 1);
  }
  return b;
}

/** A small carried bundle (chains shared by the generators, sway chains) trained on synthetic episodes. */
function carriedToyBundle(): Bundle {
  const eps = [syntheticEpisode(310, 10), syntheticEpisode(311, 10)];
  return trainCarriedBundle(
    eps.map((e) => e.episode),
    eps.map((e) => e.features),
    { seed: 3, quick: true },
    { trainingSubjects: ['synthetic'] },
  ).bundle;
}

const SHIPPED = 'models/default.json';
const bundles: [string, () => Bundle][] = [
  ['toy bundle (random strong coupling)', toyBundle],
  ['carried toy bundle', carriedToyBundle],
];
if (existsSync(SHIPPED))
  bundles.unshift([SHIPPED, () => parseBundle(readFileSync(SHIPPED, 'utf8'), SHIPPED)]);

describe.each(bundles)('optimized synthesis equals the straightforward one bit for bit: %s', (_, load) => {
  const bundle = load();
  // A long input, then a shorter one: the samplers' and the smoother's reused scratch buffers must not leak.
  const inputs = [randomInput(25, 31), randomInput(6, 32)];
  for (const model of ['lhmm', 'tplhmm', 'ctplhmm'] as const)
    for (const output of ['means', 'smooth'] as const)
      it(`${model}, ${output}`, () => {
        for (const [n, { phones, features }] of inputs.entries())
          for (const [seed, f] of [
            [11, features],
            [12, undefined],
          ] as const) {
            const got = synthesizeDetailed(bundle, { phones, features: f }, { model, seed, output });
            const want = refSynthesize(bundle, phones, f, model, output, seed);
            expect(got.segments.length).toBeGreaterThan(n === 0 ? 40 : 8);
            for (let c = 0; c < N_STREAMS; c++) {
              expect(firstDifference(got.states[c], want.states[c])).toBe(-1);
              expect(firstDifference(got.means[c], want.means[c])).toBe(-1);
              expect(firstDifference(got.posture[c], want.posture[c])).toBe(-1);
              expect(firstDifference(got.streams[c], want.streams[c])).toBe(-1);
            }
          }
      });
});

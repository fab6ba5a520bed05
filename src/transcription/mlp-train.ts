/**
 * Training the frame classifier by hand: mini-batch AdamW (Loshchilov & Hutter) on the
 * class-weighted softmax cross-entropy
 *   L = sum_i w_{y_i} (-log p_{y_i}(x_i)) / sum_i w_{y_i},
 * whose gradient w.r.t. the logits z_i is w_{y_i} (p_i - onehot(y_i)) / sum w. Backpropagation
 * through the ReLU layers is written out; the learning rate follows a cosine decay. When a
 * validation set is given, the epoch with the best validation (weighted) accuracy is kept.
 */
import type { Rng } from '../core/prng.ts';
import { dense, initMlp, type Mlp, mlpForward, mlpSizes, softmaxRows } from './mlp.ts';

export interface TrainSet {
  /** n x dim inputs, already normalised. */
  x: Float32Array;
  /** Class index per row. */
  y: Uint8Array | Int32Array;
  n: number;
  dim: number;
}

export interface TrainOptions {
  hidden: readonly number[];
  nClasses: number;
  epochs: number;
  batchSize: number;
  learningRate: number;
  weightDecay: number;
  /** Per-class loss weights (length nClasses). Default: inverse square root of frequency. */
  classWeights?: Float64Array;
  validation?: TrainSet;
  /** Start from these weights (fine-tuning) instead of a fresh He initialisation; not modified. */
  init?: Mlp;
  onEpoch?: (info: { epoch: number; loss: number; validationAccuracy?: number }) => void;
}

export const DEFAULT_TRAIN: Omit<TrainOptions, 'nClasses'> = {
  hidden: [64, 64],
  epochs: 12,
  batchSize: 128,
  learningRate: 2e-3,
  weightDecay: 1e-4,
};

/**
 * Class weights (count / total)^-1/2, normalised to mean 1 over the classes present; absent
 * classes get 0 (they never occur in the loss anyway).
 */
export function inverseSqrtFrequencyWeights(y: ArrayLike<number>, nClasses: number): Float64Array {
  const counts = new Float64Array(nClasses);
  for (let i = 0; i < y.length; i++) counts[y[i]]++;
  const w = new Float64Array(nClasses);
  let sum = 0;
  let present = 0;
  for (let c = 0; c < nClasses; c++) {
    if (counts[c] > 0) {
      w[c] = 1 / Math.sqrt(counts[c] / y.length);
      sum += w[c];
      present++;
    }
  }
  for (let c = 0; c < nClasses; c++) w[c] = present > 0 ? (w[c] * present) / sum : 0;
  return w;
}

/** Plain accuracy of the argmax (weights = null) or class-weighted accuracy. */
export function accuracy(mlp: Mlp, set: TrainSet, weights: Float64Array | null = null): number {
  const chunk = 4096;
  const k = mlp.layers[mlp.layers.length - 1].nOut;
  let hit = 0;
  let tot = 0;
  for (let s = 0; s < set.n; s += chunk) {
    const m = Math.min(chunk, set.n - s);
    const p = mlpForward(mlp, set.x.subarray(s * set.dim, (s + m) * set.dim), m);
    for (let i = 0; i < m; i++) {
      let best = 0;
      for (let j = 1; j < k; j++) if (p[i * k + j] > p[i * k + best]) best = j;
      const y = set.y[s + i];
      const w = weights ? weights[y] : 1;
      tot += w;
      if (best === y) hit += w;
    }
  }
  return tot > 0 ? hit / tot : 0;
}

function cloneMlp(m: Mlp): Mlp {
  return { layers: m.layers.map((l) => ({ ...l, w: l.w.slice(), b: l.b.slice() })) };
}

export function trainMlp(set: TrainSet, options: TrainOptions, rng: Rng): { mlp: Mlp; finalLoss: number } {
  const o = { ...DEFAULT_TRAIN, ...options };
  const sizes = [set.dim, ...o.hidden, o.nClasses];
  const mlp = o.init
    ? {
        layers: o.init.layers.map((l) => ({ nIn: l.nIn, nOut: l.nOut, w: l.w.slice(), b: l.b.slice() })),
      }
    : initMlp(sizes, rng.fork('init'));
  if (o.init && mlpSizes(mlp).join() !== sizes.join())
    throw new RangeError(
      `the initial network is ${mlpSizes(mlp).join('-')}, the data need ${sizes.join('-')}`,
    );
  const L = mlp.layers.length;
  const cw = o.classWeights ?? inverseSqrtFrequencyWeights(set.y, o.nClasses);
  const B = o.batchSize;
  // Adam moments and gradients per layer.
  const mW = mlp.layers.map((l) => new Float32Array(l.w.length));
  const vW = mlp.layers.map((l) => new Float32Array(l.w.length));
  const mB = mlp.layers.map((l) => new Float32Array(l.b.length));
  const vB = mlp.layers.map((l) => new Float32Array(l.b.length));
  const gW = mlp.layers.map((l) => new Float32Array(l.w.length));
  const gB = mlp.layers.map((l) => new Float32Array(l.b.length));
  // Activations (acts[0] is the batch input) and their gradients.
  const acts = sizes.map((s) => new Float32Array(B * s));
  const grads = sizes.map((s) => new Float32Array(B * s));
  const order = new Int32Array(set.n);
  for (let i = 0; i < set.n; i++) order[i] = i;
  const shuffleRng = rng.fork('shuffle');
  const beta1 = 0.9;
  const beta2 = 0.999;
  const eps = 1e-8;
  let step = 0;
  const stepsPerEpoch = Math.ceil(set.n / B);
  const totalSteps = stepsPerEpoch * o.epochs;
  let best: Mlp | null = null;
  let bestAcc = -1;
  let finalLoss = Number.NaN;

  for (let epoch = 0; epoch < o.epochs; epoch++) {
    for (let i = set.n - 1; i > 0; i--) {
      const j = shuffleRng.int(i + 1);
      const t = order[i];
      order[i] = order[j];
      order[j] = t;
    }
    let lossSum = 0;
    let lossW = 0;
    for (let s = 0; s < set.n; s += B) {
      const m = Math.min(B, set.n - s);
      const x0 = acts[0];
      for (let i = 0; i < m; i++)
        x0.set(set.x.subarray(order[s + i] * set.dim, (order[s + i] + 1) * set.dim), i * set.dim);
      for (let l = 0; l < L; l++) dense(mlp.layers[l], acts[l], m, l + 1 < L, acts[l + 1]);
      const k = o.nClasses;
      const p = softmaxRows(acts[L], m, k);
      let wSum = 0;
      for (let i = 0; i < m; i++) wSum += cw[set.y[order[s + i]]];
      if (wSum <= 0) continue;
      const gOut = grads[L];
      for (let i = 0; i < m; i++) {
        const y = set.y[order[s + i]];
        const w = cw[y] / wSum;
        lossSum += cw[y] * -Math.log(Math.max(p[i * k + y], 1e-30));
        for (let j = 0; j < k; j++) gOut[i * k + j] = w * (p[i * k + j] - (j === y ? 1 : 0));
      }
      lossW += wSum;
      // Backward pass.
      for (let l = L - 1; l >= 0; l--) {
        const { nIn, nOut, w } = mlp.layers[l];
        const gw = gW[l];
        const gb = gB[l];
        gw.fill(0);
        gb.fill(0);
        const a = acts[l];
        const g = grads[l + 1];
        for (let i = 0; i < m; i++) {
          const go = i * nOut;
          for (let j = 0; j < nOut; j++) gb[j] += g[go + j];
          const ao = i * nIn;
          for (let q = 0; q < nIn; q++) {
            const av = a[ao + q];
            if (av === 0) continue;
            const wo = q * nOut;
            for (let j = 0; j < nOut; j++) gw[wo + j] += av * g[go + j];
          }
        }
        if (l > 0) {
          const ga = grads[l];
          for (let i = 0; i < m; i++) {
            const go = i * nOut;
            const ao = i * nIn;
            for (let q = 0; q < nIn; q++) {
              // ReLU derivative: the stored activation is > 0 exactly where the unit was active.
              if (a[ao + q] <= 0) {
                ga[ao + q] = 0;
                continue;
              }
              const wo = q * nOut;
              let sum = 0;
              for (let j = 0; j < nOut; j++) sum += w[wo + j] * g[go + j];
              ga[ao + q] = sum;
            }
          }
        }
      }
      step++;
      const lr = 0.5 * o.learningRate * (1 + Math.cos((Math.PI * (step - 1)) / totalSteps));
      const c1 = 1 - beta1 ** step;
      const c2 = 1 - beta2 ** step;
      for (let l = 0; l < L; l++) {
        const layer = mlp.layers[l];
        adamUpdate(layer.w, gW[l], mW[l], vW[l], lr, c1, c2, beta1, beta2, eps, o.weightDecay);
        adamUpdate(layer.b, gB[l], mB[l], vB[l], lr, c1, c2, beta1, beta2, eps, 0);
      }
    }
    finalLoss = lossW > 0 ? lossSum / lossW : Number.NaN;
    let validationAccuracy: number | undefined;
    if (o.validation && o.validation.n > 0) {
      validationAccuracy = accuracy(mlp, o.validation, cw);
      if (validationAccuracy > bestAcc) {
        bestAcc = validationAccuracy;
        best = cloneMlp(mlp);
      }
    }
    o.onEpoch?.({ epoch, loss: finalLoss, validationAccuracy });
  }
  return { mlp: best ?? mlp, finalLoss };
}

function adamUpdate(
  p: Float32Array,
  g: Float32Array,
  m: Float32Array,
  v: Float32Array,
  lr: number,
  c1: number,
  c2: number,
  beta1: number,
  beta2: number,
  eps: number,
  decay: number,
): void {
  for (let i = 0; i < p.length; i++) {
    const gi = g[i];
    m[i] = beta1 * m[i] + (1 - beta1) * gi;
    v[i] = beta2 * v[i] + (1 - beta2) * gi * gi;
    p[i] -= lr * (m[i] / c1 / (Math.sqrt(v[i] / c2) + eps) + decay * p[i]);
  }
}

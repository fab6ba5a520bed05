/**
 * Exact inference for small CTPLHMMs in the product state space (algorithms.md 3.1 and 3.6 item 1):
 * joint state S = (s^1..s^C), A_t(S, S') = prod_c P(s'^c | S, phi_t), b(S) = prod_c b^c(s^c), run
 * through the scaled forward-backward of 1.2. Cost O(T * J * prod_c deg_c) with J = prod_c N_c, so it is
 * only for the 2-3-stream checks (J <= 4096). It is the reference the Gibbs sampler, the particle
 * filter and MCEM are tested against, and with `builder` it supplies the exact E-step (joint xi) for
 * exact EM.
 */
import type { ExampleBuilder } from './mstep.ts';
import type { CoupledStructure, SequenceFrames } from './structure.ts';

export const MAX_JOINT_STATES = 4096;

export interface ExactPosterior {
  logLik: number;
  /** gamma[c][t*N_c + i] = P(s^c_t = i | y). */
  gamma: Float64Array[];
  /** cooc[c][d][a*N_d + b] = sum_t P(s^c_t = a, s^d_t = b | y) (c < d; others null). */
  cooc: (Float64Array | null)[][];
}

interface JointTopology {
  J: number;
  strides: number[];
  /** Joint state -> chain states. */
  tuples: Int16Array;
  /** Successors of S: succS[succOff[S] .. succOff[S+1]]; for each, the successor position per chain. */
  succOff: Int32Array;
  succS: Int32Array;
  succPos: Int16Array;
}

function jointTopology(m: CoupledStructure): JointTopology {
  const C = m.C;
  const strides: number[] = [];
  let J = 1;
  for (const ch of m.chains) {
    strides.push(J);
    J *= ch.N;
  }
  if (J > MAX_JOINT_STATES) throw new RangeError(`product space has ${J} states (limit ${MAX_JOINT_STATES})`);
  const tuples = new Int16Array(J * C);
  for (let S = 0; S < J; S++)
    for (let c = 0; c < C; c++) tuples[S * C + c] = Math.floor(S / strides[c]) % m.chains[c].N;
  const succOff = new Int32Array(J + 1);
  const lists: number[] = [];
  const pos: number[] = [];
  const k = new Int32Array(C);
  for (let S = 0; S < J; S++) {
    const degs = m.chains.map((ch, c) => ch.off[tuples[S * C + c] + 1] - ch.off[tuples[S * C + c]]);
    k.fill(0);
    for (;;) {
      let S2 = 0;
      for (let c = 0; c < C; c++) {
        const ch = m.chains[c];
        S2 += ch.tgt[ch.off[tuples[S * C + c]] + k[c]] * strides[c];
        pos.push(k[c]);
      }
      lists.push(S2);
      let c = 0;
      while (c < C && ++k[c] === degs[c]) k[c++] = 0;
      if (c === C) break;
    }
    succOff[S + 1] = lists.length;
  }
  return { J, strides, tuples, succOff, succS: Int32Array.from(lists), succPos: Int16Array.from(pos) };
}

/** P_t(S -> succ) for every frame t >= 1, flat [t][edge of the joint topology]. */
function jointTransitions(m: CoupledStructure, seq: SequenceFrames, top: JointTopology): Float64Array {
  const C = m.C;
  const { T } = seq;
  const { J, tuples, succOff, succPos } = top;
  const nE = succOff[J];
  const P = new Float64Array(T * nE);
  const maxDeg = Math.max(...m.chains.map((ch) => ch.maxDeg));
  const pc = m.chains.map(() => new Float64Array(maxDeg));
  for (let t = 1; t < T; t++) {
    for (let S = 0; S < J; S++) {
      for (let c = 0; c < C; c++) {
        const ch = m.chains[c];
        const i = tuples[S * C + c];
        const eW = seq.frames[c].eW;
        let z = 0;
        for (let e = ch.off[i]; e < ch.off[i + 1]; e++) {
          let v = eW[t * ch.nnz + e];
          for (let d = 0; d < C; d++) if (d !== c) v *= m.eU[c][d]![tuples[S * C + d] * ch.N + ch.tgt[e]];
          pc[c][e - ch.off[i]] = v;
          z += v;
        }
        for (let k = 0; k < ch.off[i + 1] - ch.off[i]; k++) pc[c][k] /= z;
      }
      for (let q = succOff[S]; q < succOff[S + 1]; q++) {
        let v = 1;
        for (let c = 0; c < C; c++) v *= pc[c][succPos[q * C + c]];
        P[t * nE + q] = v;
      }
    }
  }
  return P;
}

/**
 * Exact posterior of one sequence. With `builder`, adds the exact expected transition counts
 * (sum over S' of xi_t(S, S') per chain target) as examples of sequence `seqIndex`.
 */
export function exactPosterior(
  m: CoupledStructure,
  seq: SequenceFrames,
  builder?: ExampleBuilder,
  seqIndex = 0,
): ExactPosterior {
  const C = m.C;
  const { T } = seq;
  const top = jointTopology(m);
  const { J, tuples, succOff, succS, succPos } = top;
  const nE = succOff[J];
  const P = jointTransitions(m, seq, top);
  const e = new Float64Array(T * J);
  let logShift = 0;
  for (let t = 0; t < T; t++) {
    for (let c = 0; c < C; c++) logShift += seq.frames[c].logBMax[t];
    for (let S = 0; S < J; S++) {
      let v = 1;
      for (let c = 0; c < C; c++) v *= seq.frames[c].eB[t * m.chains[c].N + tuples[S * C + c]];
      e[t * J + S] = v;
    }
  }
  const alpha = new Float64Array(T * J);
  const scale = new Float64Array(T);
  let ll = logShift;
  for (let t = 0; t < T; t++) {
    const row = t * J;
    if (t === 0) {
      for (let S = 0; S < J; S++) {
        let v = e[S];
        for (let c = 0; c < C; c++) v *= m.chains[c].pi[tuples[S * C + c]];
        alpha[S] = v;
      }
    } else {
      const prev = row - J;
      for (let S = 0; S < J; S++) {
        const a = alpha[prev + S];
        if (a === 0) continue;
        for (let q = succOff[S]; q < succOff[S + 1]; q++) alpha[row + succS[q]] += a * P[t * nE + q];
      }
      for (let S = 0; S < J; S++) alpha[row + S] *= e[row + S];
    }
    let s = 0;
    for (let S = 0; S < J; S++) s += alpha[row + S];
    scale[t] = s;
    ll += Math.log(s);
    for (let S = 0; S < J; S++) alpha[row + S] /= s;
  }
  const beta = new Float64Array(T * J);
  for (let S = 0; S < J; S++) beta[(T - 1) * J + S] = 1;
  for (let t = T - 2; t >= 0; t--) {
    const row = t * J;
    const nxt = row + J;
    for (let S = 0; S < J; S++) {
      let v = 0;
      for (let q = succOff[S]; q < succOff[S + 1]; q++) {
        const S2 = succS[q];
        v += P[(t + 1) * nE + q] * e[nxt + S2] * beta[nxt + S2];
      }
      beta[row + S] = v / scale[t + 1];
    }
  }
  const gamma = m.chains.map((ch) => new Float64Array(T * ch.N));
  const cooc: (Float64Array | null)[][] = [];
  for (let c = 0; c < C; c++) {
    cooc.push([]);
    for (let d = 0; d < C; d++) cooc[c].push(d > c ? new Float64Array(m.chains[c].N * m.chains[d].N) : null);
  }
  for (let t = 0; t < T; t++) {
    const row = t * J;
    let z = 0;
    for (let S = 0; S < J; S++) z += alpha[row + S] * beta[row + S];
    for (let S = 0; S < J; S++) {
      const g = (alpha[row + S] * beta[row + S]) / z;
      if (g === 0) continue;
      for (let c = 0; c < C; c++) {
        const a = tuples[S * C + c];
        gamma[c][t * m.chains[c].N + a] += g;
        for (let d = c + 1; d < C; d++) cooc[c][d]![a * m.chains[d].N + tuples[S * C + d]] += g;
      }
    }
  }
  if (builder) {
    // Joint states with posterior weight below 1e-10 at t-1 are dropped (algorithms.md 2.3: store only
    // examples with g_t > 1e-8): they change the M-step objective by less than that weight.
    const tuple = new Int16Array(C);
    const xiBuf = new Float64Array(
      Math.max(1, ...Array.from({ length: J }, (_, S) => succOff[S + 1] - succOff[S])),
    );
    for (let t = 1; t < T; t++) {
      const row = t * J;
      const prev = row - J;
      for (let S = 0; S < J; S++) {
        const a = alpha[prev + S];
        if (a === 0) continue;
        let g = 0;
        for (let q = succOff[S]; q < succOff[S + 1]; q++) {
          const S2 = succS[q];
          const xi = (a * P[t * nE + q] * e[row + S2] * beta[row + S2]) / scale[t];
          xiBuf[q - succOff[S]] = xi;
          g += xi;
        }
        if (g < 1e-10) continue;
        for (let c = 0; c < C; c++) tuple[c] = tuples[S * C + c];
        const id = builder.example(seqIndex, t, null, tuple, seq.phi ? seq.phi[t] : null);
        for (let q = succOff[S]; q < succOff[S + 1]; q++) {
          const xi = xiBuf[q - succOff[S]];
          if (xi === 0) continue;
          for (let c = 0; c < C; c++) builder.add(c, id, succPos[q * C + c], xi);
        }
      }
    }
  }
  return { logLik: ll, gamma, cooc };
}

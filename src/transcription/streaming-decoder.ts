/**
 * Phone decisions on line with a fixed lag: a Viterbi over a frame-level HMM made from the model's
 * segment model (duration-viterbi.ts), decided `lag` frames after each frame's posterior arrives.
 *
 * The HMM: each phone j is a chain of m_j = minFrames states that must be passed in order (its
 * shortest duration), the last of them with a self-loop whose stay probability gives the phone's
 * mean duration (the log-normal's mean); leaving it goes to the first state of another phone with
 * the bigram transition renormalised over the other phones. Scores as the offline decoder's:
 * kappa (log P(j | x_t) - log P(j)) per frame, w_d on the duration terms, w_a on the transitions.
 *
 * Fixed-lag decision with commitment: when frame t arrives, frame t - lag is decided from the best
 * path ending at t and fixed, and every path that does not pass through the decided state is
 * dropped (the scores of the last `lag` frames are recomputed from it), so the decisions form one
 * path of the HMM: a phone never lasts less than its minimum duration.
 */
import type { DecodeOptions, SegmentModel } from './duration-viterbi.ts';
import { DEFAULT_DECODE } from './duration-viterbi.ts';

const NEG = Number.NEGATIVE_INFINITY;

interface Edge {
  from: number;
  logp: number;
}

export class StreamingPhoneDecoder {
  readonly lag: number;
  readonly nClasses: number;
  private readonly nStates: number;
  /** Class of each HMM state. */
  private readonly classOf: Int32Array;
  /** Incoming edges per state. */
  private readonly incoming: Edge[][];
  private readonly logInit: Float64Array;
  private readonly logPrior: Float64Array;
  private readonly kappa: number;
  // Ring of lag + 1 frames: scores, back-pointers and the emissions (for the recomputation).
  private readonly ring: number;
  private readonly delta: Float64Array[];
  private readonly psi: Int32Array[];
  private readonly emit: Float64Array[];
  private t = 0;
  private decided = 0;

  constructor(model: SegmentModel, options: DecodeOptions & { lag?: number } = {}) {
    const o = { ...DEFAULT_DECODE, ...options };
    this.lag = Math.max(0, Math.floor(options.lag ?? 2));
    const K = model.nClasses;
    this.nClasses = K;
    const m: number[] = [];
    for (let j = 0; j < K; j++) m.push(model.active[j] ? Math.max(1, model.durations[j].minFrames) : 0);
    const firstOf = new Int32Array(K).fill(-1);
    const classOf: number[] = [];
    for (let j = 0; j < K; j++) {
      if (m[j] === 0) continue;
      firstOf[j] = classOf.length;
      for (let i = 0; i < m[j]; i++) classOf.push(j);
    }
    this.nStates = classOf.length;
    this.classOf = Int32Array.from(classOf);
    const incoming: Edge[][] = Array.from({ length: this.nStates }, () => []);
    for (let j = 0; j < K; j++) {
      if (m[j] === 0) continue;
      const f = firstOf[j];
      for (let i = 1; i < m[j]; i++) incoming[f + i].push({ from: f + i - 1, logp: 0 });
      const last = f + m[j] - 1;
      const d = model.durations[j];
      const mean = Math.exp(d.logMean + (d.logSd * d.logSd) / 2);
      // Expected frames in the self-looping last state: mean - (m - 1), at least 1.
      const tail = Math.max(1, mean - (m[j] - 1));
      const stay = 1 - 1 / tail;
      if (stay > 0) incoming[last].push({ from: last, logp: o.durationWeight * Math.log(stay) });
      const leave = o.durationWeight * Math.log(1 - stay);
      let z = 0;
      for (let k = 0; k < K; k++) if (k !== j && m[k] > 0) z += Math.exp(model.logTransition[j][k]);
      for (let k = 0; k < K; k++) {
        if (k === j || m[k] === 0 || !(z > 0)) continue;
        const lt = model.logTransition[j][k] - Math.log(z);
        if (Number.isFinite(lt))
          incoming[firstOf[k]].push({ from: last, logp: leave + o.transitionWeight * lt });
      }
    }
    this.incoming = incoming;
    this.logInit = new Float64Array(this.nStates).fill(NEG);
    for (let j = 0; j < K; j++)
      if (m[j] > 0) this.logInit[firstOf[j]] = o.transitionWeight * model.logInitial[j];
    this.logPrior = Float64Array.from(model.logPrior, (v) => (Number.isFinite(v) ? v : 0));
    this.kappa = o.acousticScale;
    this.ring = this.lag + 1;
    this.delta = Array.from({ length: this.ring }, () => new Float64Array(this.nStates));
    this.psi = Array.from({ length: this.ring }, () => new Int32Array(this.nStates));
    this.emit = Array.from({ length: this.ring }, () => new Float64Array(K));
  }

  /** Frames decided so far. */
  get decidedFrames(): number {
    return this.decided;
  }

  /** One frame's class posteriors (nClasses values); returns the classes decided by it (0 or 1 of them). */
  push(posterior: ArrayLike<number>): number[] {
    const K = this.nClasses;
    const e = this.emit[this.t % this.ring];
    for (let j = 0; j < K; j++)
      e[j] = this.kappa * (Math.log(Math.max(posterior[j], 1e-12)) - this.logPrior[j]);
    this.step(this.t);
    this.t++;
    if (this.t - this.decided > this.lag) return [this.commit()];
    return [];
  }

  /** End of the stream: the frames still undecided, from the best path. */
  flush(): number[] {
    const out: number[] = [];
    while (this.decided < this.t) out.push(this.commit());
    return out;
  }

  private step(t: number): void {
    const d = this.delta[t % this.ring];
    const p = this.psi[t % this.ring];
    const e = this.emit[t % this.ring];
    if (t === 0) {
      for (let s = 0; s < this.nStates; s++) {
        d[s] = this.logInit[s] + e[this.classOf[s]];
        p[s] = -1;
      }
    } else {
      const prev = this.delta[(t - 1) % this.ring];
      for (let s = 0; s < this.nStates; s++) {
        let best = NEG;
        let arg = -1;
        for (const edge of this.incoming[s]) {
          const v = prev[edge.from] + edge.logp;
          if (v > best) {
            best = v;
            arg = edge.from;
          }
        }
        d[s] = best + e[this.classOf[s]];
        p[s] = arg;
      }
    }
    // Keep the numbers near 0 (the best score of each frame is 0).
    let mx = NEG;
    for (let s = 0; s < this.nStates; s++) if (d[s] > mx) mx = d[s];
    if (Number.isFinite(mx)) for (let s = 0; s < this.nStates; s++) d[s] -= mx;
  }

  /** Decides frame `decided` from the best path ending at the newest frame, and drops the others. */
  private commit(): number {
    const newest = this.t - 1;
    const c = this.decided;
    let s = 0;
    const last = this.delta[newest % this.ring];
    for (let i = 1; i < this.nStates; i++) if (last[i] > last[s]) s = i;
    for (let k = newest; k > c; k--) s = this.psi[k % this.ring][s];
    // Only the decided state survives at frame c; the later frames are rescored from it.
    const dc = this.delta[c % this.ring];
    for (let i = 0; i < this.nStates; i++) if (i !== s) dc[i] = NEG;
    dc[s] = 0;
    for (let k = c + 1; k <= newest; k++) this.step(k);
    this.decided++;
    return this.classOf[s];
  }
}

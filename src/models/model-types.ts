/**
 * Parameter shapes shared by the three model types (paper section 3; ../shared/algorithms.md 1-3).
 * Plain arrays so a bundle is plain JSON. A chain state i may move only to succ[i] (the loop
 * topology of algorithms.md 1.1); every per-transition array is indexed [i][k] with k the
 * position of the successor in succ[i], so transitions outside the topology do not exist at all.
 */
export interface LoopChain {
  nStates: number;
  /** succ[i] = allowed successor states of i, e.g. [i, i+1, i-1] and [N-1 -> 0] for the loop. */
  succ: number[][];
  /** Fixed interval Gaussians (paper section 3): mean and standard deviation of each state's PDF. */
  means: number[];
  sds: number[];
  /** Start distribution over states. */
  pi: number[];
}

/** LHMM: constant transitions A[i][k] = P(succ[i][k] | i). */
export interface LhmmParams extends LoopChain {
  A: number[][];
}

/**
 * TPLHMM: a_ij(t) = softmax_k(W[i][k] . phi_t) over succ[i] (paper eq. 1, algorithms.md 2.1);
 * phi_t has `featureDim` entries, phi_t[0] = 1 (the bias).
 */
export interface TplhmmParams extends LoopChain {
  featureDim: number;
  /** W[i][k][d] */
  W: number[][][];
}

/**
 * CTPLHMM (algorithms.md 3.3): chain c's logit of target j = succ_c[i][k] is
 * W_c[i][k] . phi_t + sum over d != c of U[c][d][s^d_{t-1}][j].
 * U[c][c] is unused (kept empty).
 */
export interface CtplhmmParams {
  chains: TplhmmParams[];
  /** U[c][d][parentState][childTarget] */
  U: number[][][][];
}

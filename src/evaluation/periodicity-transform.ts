/**
 * Sethares & Staley's Periodicity Transform (IEEE TSP 47(11), 1999; the paper's ref. [17]) as
 * described in ../shared/algorithms.md 4: the projection onto the p-periodic subspace, the periodic
 * norm, faithful ports of the MATLAB toolbox's small2large, mbest and bestcorrelation, and the
 * bias-corrected main-period rule of 4.3-4.4 that Table 1 uses.
 */

/** Orthogonal projection onto P_p: every sample gets the mean of its phase class (projectp.m). */
export function projectPeriodic(s: ArrayLike<number>, p: number): Float64Array {
  const n = s.length;
  const out = new Float64Array(n);
  for (let shift = 0; shift < p && shift < n; shift++) {
    let sum = 0;
    let count = 0;
    for (let k = shift; k < n; k += p) {
      sum += s[k];
      count++;
    }
    const m = sum / count;
    for (let k = shift; k < n; k += p) out[k] = m;
  }
  return out;
}

/** ||x|| = sqrt((1/N) sum x^2) (periodnorm.m). */
export function periodNorm(x: ArrayLike<number>): number {
  if (x.length === 0) return 0;
  let s = 0;
  for (let i = 0; i < x.length; i++) s += x[i] * x[i];
  return Math.sqrt(s / x.length);
}

function sub(a: ArrayLike<number>, b: ArrayLike<number>): Float64Array {
  const out = new Float64Array(a.length);
  for (let i = 0; i < a.length; i++) out[i] = a[i] - b[i];
  return out;
}

export interface PtComponent {
  period: number;
  /** norm / ||s_original|| (mbest, small2large: fractional norm removed). */
  power: number;
  basis: Float64Array;
}

/** small2large.m: p = 1..numper in order, keep a projection when it removes > thresh of the norm. */
export function smallToLarge(s0: ArrayLike<number>, thresh: number, numper = s0.length / 2): PtComponent[] {
  let s: Float64Array = Float64Array.from(s0);
  const norm0 = periodNorm(s);
  const out: PtComponent[] = [];
  if (norm0 === 0) return out;
  for (let p = 1; p <= numper; p++) {
    const bas = projectPeriodic(s, p);
    const r = sub(s, bas);
    const imp = (periodNorm(s) - periodNorm(r)) / norm0;
    if (imp > thresh) {
      s = r;
      out.push({ period: p, power: imp, basis: bas });
    }
  }
  return out;
}

/** Proper divisors of p, including 1 (factorp.m); [1] for p = 1. */
export function properFactors(p: number): number[] {
  if (p <= 1) return [1];
  const f: number[] = [];
  for (let q = 1; q < p; q++) if (p % q === 0) f.push(q);
  return f;
}

/**
 * mbest.m, faithfully: step 1 greedily takes the m periods in 1..n with the largest projection
 * norm (subtracting each); step 2 splits an entry onto its best factor when the split parts are
 * jointly stronger than the entry plus the last one, both beat the weakest, and the factor is new.
 */
export function mBest(s0: ArrayLike<number>, m = 10, n = s0.length / 3): PtComponent[] {
  let s: Float64Array = Float64Array.from(s0);
  const norm0 = periodNorm(s);
  const len = s.length;
  let listp = new Array<number>(m).fill(0);
  let listnorm = new Array<number>(m).fill(0);
  let listbas: Float64Array[] = Array.from({ length: m }, () => new Float64Array(len));
  for (let i = 0; i < m; i++) {
    let maxnorm = 0;
    let maxp = 0;
    let maxbas: Float64Array = new Float64Array(len);
    for (let p = 1; p <= n; p++) {
      const bas = projectPeriodic(s, p);
      const nb = periodNorm(bas);
      if (nb > maxnorm) {
        maxp = p;
        maxnorm = nb;
        maxbas = bas;
      }
    }
    listp[i] = maxp;
    listnorm[i] = maxnorm;
    listbas[i] = maxbas;
    s = sub(s, maxbas);
  }
  let listchange = m > 1;
  let guard = 0;
  while (listchange && guard++ < 1000) {
    let i = 0;
    while (i < m - 1) {
      listchange = false;
      let maxnorm = 0;
      let maxp = 1;
      let maxbas = listbas[i];
      for (const q of properFactors(listp[i])) {
        const bas = projectPeriodic(listbas[i], q);
        const nb = periodNorm(bas);
        if (nb >= maxnorm) {
          maxp = q;
          maxnorm = nb;
          maxbas = bas;
        }
      }
      const xbig = maxbas;
      const xsmall = sub(listbas[i], xbig);
      const nbig = periodNorm(xbig);
      const nsmall = periodNorm(xsmall);
      const minq = Math.min(...listnorm);
      const twice = listp.includes(maxp);
      if (nsmall + nbig > listnorm[m - 1] + listnorm[i] && nsmall > minq && nbig > minq && !twice) {
        listchange = true;
        listnorm = [...listnorm.slice(0, i), nbig, nsmall, ...listnorm.slice(i + 1, m - 1)];
        listp = [...listp.slice(0, i), maxp, ...listp.slice(i, m - 1)];
        listbas = [...listbas.slice(0, i), xbig, xsmall, ...listbas.slice(i + 1, m - 1)];
      } else {
        i++;
      }
    }
  }
  return listp.map((p, i) => ({ period: p, power: norm0 > 0 ? listnorm[i] / norm0 : 0, basis: listbas[i] }));
}

/** bestcorrelation.m: the single periodic basis vector best correlated with s, projected out in turn. */
export function bestCorrelation(
  s0: ArrayLike<number>,
  ratpower = 0.01,
  numiter = 10,
  longper = Math.round(s0.length / 3),
): PtComponent[] {
  let s: Float64Array = Float64Array.from(s0);
  const n = s.length;
  const norm0 = periodNorm(s);
  let oldnorm = norm0;
  const out: PtComponent[] = [];
  if (norm0 === 0) return out;
  for (let it = 0; it < numiter; it++) {
    let maxcor = 0;
    let maxp = 1;
    for (let k = 1; k <= longper; k++) {
      for (let shift = 0; shift < k; shift++) {
        let sum = 0;
        for (let j = shift; j < n; j += k) sum += s[j];
        if (Math.abs(sum) > maxcor) {
          maxcor = Math.abs(sum);
          maxp = k;
        }
      }
    }
    const bas = projectPeriodic(s, maxp);
    s = sub(s, bas);
    const test = (oldnorm - periodNorm(s)) / norm0;
    if (!(test > ratpower)) break;
    out.push({ period: maxp, power: test, basis: bas });
    oldnorm = periodNorm(s);
  }
  return out;
}

/** Mean removal, and optional least-squares linear detrend (algorithms.md 4.4 step 1). */
export function detrend(x: ArrayLike<number>, linear: boolean): Float64Array {
  const n = x.length;
  const out = new Float64Array(n);
  if (n === 0) return out;
  let mx = 0;
  for (let i = 0; i < n; i++) mx += x[i];
  mx /= n;
  let slope = 0;
  const mt = (n - 1) / 2;
  if (linear && n > 2) {
    let num = 0;
    let den = 0;
    for (let i = 0; i < n; i++) {
      num += (i - mt) * (x[i] - mx);
      den += (i - mt) * (i - mt);
    }
    slope = num / den;
  }
  for (let i = 0; i < n; i++) out[i] = x[i] - mx - slope * (i - mt);
  return out;
}

/**
 * Projection onto the sequences of real-valued period T, by folding: sample k has phase k mod T,
 * phases are binned into B = round(T) equal bins and every sample gets its bin's mean. For integer
 * T this is exactly projectPeriodic. Non-integer periods matter: with integer p only, a 8 Hz sine at
 * 125 fps (T = 15.625) is captured far better by p = 47 (3 T = 46.9) than by 15 or 16, so the
 * integer rule reports 2.66 Hz once a segment holds many cycles. Returns the projection and the
 * number of non-empty bins (the noise-capture bias is bins/N, as p/N for integer p).
 */
function projectFolded(x: ArrayLike<number>, period: number): { basis: Float64Array; bins: number } {
  const n = x.length;
  const nb = Math.max(1, Math.round(period));
  const sum = new Float64Array(nb);
  const count = new Float64Array(nb);
  const bin = new Int32Array(n);
  const scale = nb / period;
  let phase = 0;
  for (let k = 0; k < n; k++) {
    let b = (phase * scale) | 0;
    if (b >= nb) b = nb - 1;
    phase += 1;
    if (phase >= period) phase -= period;
    bin[k] = b;
    sum[b] += x[k];
    count[b]++;
  }
  let bins = 0;
  for (let b = 0; b < nb; b++) {
    if (count[b] > 0) {
      sum[b] /= count[b];
      bins++;
    }
  }
  const basis = new Float64Array(n);
  for (let k = 0; k < n; k++) basis[k] = sum[bin[k]];
  return { basis, bins };
}

/** Which rule picked the main period. */
export type PtRule = 'fractional' | 'integer' | 'mbest';

export interface MainPeriodOptions {
  fps: number;
  /** Frequency range of the search (Hz); default 0.8-12 Hz (algorithms.md 4.4 step 2). */
  fMin?: number;
  fMax?: number;
  /** Remove a linear trend as well as the mean (default true). */
  linearDetrend?: boolean;
  /**
   * 'fractional' (default): the bias-corrected score of algorithms.md 4.3 over real-valued periods
   * (projectFolded); 'integer': the same score over integer p exactly as algorithms.md 4.4;
   * 'mbest': the faithful mbest(x, 5, floor(N/3)), main = its entry of largest power.
   */
  rule?: PtRule;
}

export interface MainComponent {
  /** The rule that produced the numbers, or 'none' when the segment allows no period / is flat. */
  rule: PtRule | 'none';
  /** Main period in frames (real-valued for the fractional rule). */
  period: number;
  frequency: number;
  /** Half peak-to-peak of the main component b* over one period (units of x). */
  amplitude: number;
  /** mean(b*^2) = ||b*||^2. */
  energy: number;
  /** energy / ||x||^2 (scale-free). */
  energyFraction: number;
  /** score(p*) = ||b*||^2/||x||^2 - bins/N (NaN for mbest). */
  score: number;
}

function rangeOf(b: Float64Array): number {
  let lo = Number.POSITIVE_INFINITY;
  let hi = Number.NEGATIVE_INFINITY;
  for (let k = 0; k < b.length; k++) {
    lo = Math.min(lo, b[k]);
    hi = Math.max(hi, b[k]);
  }
  return (hi - lo) / 2;
}

const NONE: MainComponent = {
  rule: 'none',
  period: 0,
  frequency: 0,
  amplitude: 0,
  energy: 0,
  energyFraction: 0,
  score: 0,
};

interface FoldPlan {
  periods: number[];
  /** bins[c][k]: phase bin of sample k for candidate c (depends only on T and N, not on the data). */
  bins: Int32Array[];
  /** 1/count per bin (0 for an empty bin). */
  invCounts: Float64Array[];
  nonEmpty: number[];
  maxBins: number;
}

/** Candidate periods and their bin maps, cached per (rule, N, range): most windows share N. */
const planCache = new Map<string, FoldPlan>();

function foldPlan(rule: 'fractional' | 'integer', n: number, tMin: number, tMax: number): FoldPlan {
  const key = `${rule}|${n}|${tMin}|${tMax}`;
  const hit = planCache.get(key);
  if (hit) return hit;
  const periods: number[] = [];
  if (rule === 'integer') {
    for (let p = Math.ceil(tMin); p <= Math.floor(tMax); p++) periods.push(p);
  } else {
    // Step T^2/(8N): a period error that drifts the phase by at most 1/8 cycle over the segment.
    for (let t = tMin; t <= tMax; t += Math.max(0.02, (t * t) / (8 * n))) periods.push(t);
  }
  const bins: Int32Array[] = [];
  const invCounts: Float64Array[] = [];
  const nonEmpty: number[] = [];
  let maxBins = 1;
  for (const t of periods) {
    const nb = Math.max(1, Math.round(t));
    maxBins = Math.max(maxBins, nb);
    const bin = new Int32Array(n);
    const count = new Float64Array(nb);
    // Phase accumulator, exactly as projectFolded.
    const scale = nb / t;
    let ph = 0;
    for (let k = 0; k < n; k++) {
      let b = (ph * scale) | 0;
      if (b >= nb) b = nb - 1;
      bin[k] = b;
      count[b]++;
      ph += 1;
      if (ph >= t) ph -= t;
    }
    let filled = 0;
    for (let b = 0; b < nb; b++) {
      if (count[b] > 0) {
        count[b] = 1 / count[b];
        filled++;
      }
    }
    bins.push(bin);
    invCounts.push(count);
    nonEmpty.push(filled);
  }
  const plan = { periods, bins, invCounts, nonEmpty, maxBins };
  if (planCache.size > 256) planCache.clear();
  // Long windows are rare and their plans large (candidates ~ 8N/tMin, each N ints): cache short ones only.
  if (n <= 1024) planCache.set(key, plan);
  return plan;
}

/**
 * Main periodic component of a motion segment (algorithms.md 4.3-4.4): mean (and linear trend)
 * removed, period searched in [fps/fMax, min(N/2, fps/fMin)] frames. A flat segment, or one shorter
 * than two shortest periods, gives rule 'none' and zeros.
 */
export function mainComponent(x: ArrayLike<number>, opts: MainPeriodOptions): MainComponent {
  const fps = opts.fps;
  const fMin = opts.fMin ?? 0.8;
  const fMax = opts.fMax ?? 12;
  const rule = opts.rule ?? 'fractional';
  const y = detrend(x, opts.linearDetrend ?? true);
  const n = y.length;
  const total = periodNorm(y) ** 2;
  const tMin = Math.max(2, fps / fMax);
  const tMax = Math.min(n / 2, fps / fMin);
  if (tMax < tMin || !(total > 1e-18)) return NONE;
  if (rule === 'mbest') {
    const mb = mBest(y, 5, Math.floor(n / 3));
    let top = mb[0];
    for (const c of mb) if (c.power > top.power) top = c;
    if (!top || top.period <= 0) return NONE;
    const e = periodNorm(top.basis) ** 2;
    return {
      rule,
      period: top.period,
      frequency: fps / top.period,
      amplitude: rangeOf(top.basis),
      energy: e,
      energyFraction: e / total,
      score: Number.NaN,
    };
  }
  const plan = foldPlan(rule, n, tMin, tMax);
  if (plan.periods.length === 0) return NONE;
  let best = Number.NEGATIVE_INFINITY;
  let bestT = plan.periods[0];
  const sum = new Float64Array(plan.maxBins);
  for (let c = 0; c < plan.periods.length; c++) {
    // ||fold_T y||^2 = (1/N) sum_b count_b mean_b^2, without building the projection.
    const bin = plan.bins[c];
    const inv = plan.invCounts[c];
    const nb = inv.length;
    sum.fill(0, 0, nb);
    for (let k = 0; k < n; k++) sum[bin[k]] += y[k];
    let cap = 0;
    for (let b = 0; b < nb; b++) cap += sum[b] * sum[b] * inv[b];
    const score = cap / n / total - plan.nonEmpty[c] / n;
    if (score > best) {
      best = score;
      bestT = plan.periods[c];
    }
  }
  const b = projectFolded(y, bestT).basis;
  const energy = periodNorm(b) ** 2;
  return {
    rule,
    period: bestT,
    frequency: fps / bestT,
    amplitude: rangeOf(b),
    energy,
    energyFraction: energy / total,
    score: best,
  };
}

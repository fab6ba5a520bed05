/**
 * A 1-D Gaussian mixture on log durations, fitted by EM and sized by BIC (Schwarz 1978). The planner
 * splits each phone label into duration classes with it: a short glottal gap and a long pause are both
 * `sil`, an h before a vowel and a noisy inhalation are both `fricative`, and the semi-Markov chain
 * needs to know which one it is in.
 */

export interface MixtureComponent {
  weight: number;
  mean: number;
  sd: number;
}

/** Smallest sd allowed (log units): the corpora's durations are quantised to frames. */
const MIN_SD = 0.05;

function logNormalPdf(x: number, c: MixtureComponent): number {
  const z = (x - c.mean) / c.sd;
  return -0.5 * z * z - Math.log(c.sd) - 0.5 * Math.log(2 * Math.PI);
}

function logSumExp(v: number[]): number {
  const m = Math.max(...v);
  if (!Number.isFinite(m)) return m;
  let s = 0;
  for (const x of v) s += Math.exp(x - m);
  return m + Math.log(s);
}

/** EM for k components, initialised at evenly spaced quantiles (deterministic). */
export function fitMixture(
  x: readonly number[],
  k: number,
  iterations = 200,
): { components: MixtureComponent[]; logLik: number } {
  const n = x.length;
  const sorted = [...x].sort((a, b) => a - b);
  let comps: MixtureComponent[] = [];
  const overallSd = Math.max(MIN_SD, sd(sorted));
  for (let j = 0; j < k; j++)
    comps.push({
      weight: 1 / k,
      mean: sorted[Math.min(n - 1, Math.floor(((j + 0.5) / k) * n))],
      sd: overallSd / k,
    });
  let logLik = Number.NEGATIVE_INFINITY;
  const resp = new Float64Array(n * k);
  for (let it = 0; it < iterations; it++) {
    let ll = 0;
    for (let i = 0; i < n; i++) {
      const lp = comps.map((c) => Math.log(c.weight) + logNormalPdf(x[i], c));
      const lse = logSumExp(lp);
      ll += lse;
      for (let j = 0; j < k; j++) resp[i * k + j] = Math.exp(lp[j] - lse);
    }
    comps = comps.map((_, j) => {
      let w = 0;
      let m = 0;
      for (let i = 0; i < n; i++) {
        w += resp[i * k + j];
        m += resp[i * k + j] * x[i];
      }
      m = w > 0 ? m / w : 0;
      let v = 0;
      for (let i = 0; i < n; i++) v += resp[i * k + j] * (x[i] - m) ** 2;
      return { weight: Math.max(w / n, 1e-12), mean: m, sd: Math.max(MIN_SD, Math.sqrt(w > 0 ? v / w : 0)) };
    });
    if (ll - logLik < 1e-9 * Math.abs(ll)) {
      logLik = ll;
      break;
    }
    logLik = ll;
  }
  comps.sort((a, b) => a.mean - b.mean);
  return { components: comps, logLik };
}

function sd(v: readonly number[]): number {
  const m = v.reduce((a, b) => a + b, 0) / v.length;
  return Math.sqrt(v.reduce((a, b) => a + (b - m) ** 2, 0) / v.length);
}

/**
 * The mixture with the lowest BIC among 1..maxK components, keeping only mixtures whose every
 * component holds at least `minCount` points (so each class has enough data to train on).
 */
export function selectMixture(x: readonly number[], maxK = 3, minCount = 30): MixtureComponent[] {
  let best = fitMixture(x, 1).components;
  let bestBic = Number.POSITIVE_INFINITY;
  for (let k = 1; k <= maxK; k++) {
    if (x.length < k * minCount) break;
    const { components, logLik } = fitMixture(x, k);
    if (components.some((c) => c.weight * x.length < minCount)) continue;
    const bic = (3 * k - 1) * Math.log(x.length) - 2 * logLik;
    if (bic < bestBic) {
      bestBic = bic;
      best = components;
    }
  }
  return best;
}

/** Index of the component with the highest posterior for x. */
export function assignComponent(x: number, comps: readonly MixtureComponent[]): number {
  let best = 0;
  let bestLp = Number.NEGATIVE_INFINITY;
  comps.forEach((c, j) => {
    const lp = Math.log(c.weight) + logNormalPdf(x, c);
    if (lp > bestLp) {
      bestLp = lp;
      best = j;
    }
  });
  return best;
}

/**
 * Models: training time per model type (LHMM, TPLHMM, CTPLHMM) on the simulated corpus (data/corpus,
 * subjects s1+s2; --quick: the generators ranked 5-8 by segment count) and our Baum-Welch side by side
 * with hmmlearn (Python, pip-installed into .venv when missing) on the same data and the same
 * constrained LHMM (fixed Gaussians, fixed start, sparse loop transitions).
 * Single thread throughout (the train CLI spreads generators over worker threads).
 */
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { extractFeatures } from '../../src/analysis/features.ts';
import { readCorpus } from '../../src/corpus/node/corpus-reader.ts';
import { Rng } from '../../src/core/prng.ts';
import type { AudioFeatures, Episode } from '../../src/core/types.ts';
import { CONTEXT_DIM } from '../../src/models/context-features.ts';
import { initCoupled, trainCoupled } from '../../src/models/coupled-tplhmm.ts';
import { sineTemplate } from '../../src/models/emission-templates.ts';
import { fitStreamLhmm, lhmmFromTemplate, streamRange, trainLhmm } from '../../src/models/loop-hmm.ts';
import type { LhmmParams, TplhmmParams } from '../../src/models/model-types.ts';
import { FeatureCache } from '../../src/models/node/feature-cache.ts';
import { tplhmmFromLhmm, trainTplhmm } from '../../src/models/tp-loop-hmm.ts';
import { prepareSegments } from '../../src/models/train-bundle.ts';
import {
  coupledSequences,
  groupSegments,
  templatesFor,
  trainGeneratorModels,
} from '../../src/models/train-generators.ts';
import { type Bench, type BenchFigure, timeIt } from './bench-api.ts';
import { REPO, VENV_PYTHON as PY, ensurePythonModules } from './python-env.ts';

async function corpusEpisodes(): Promise<{ episodes: Episode[]; features: AudioFeatures[] } | null> {
  const dir = join(REPO, 'data/corpus');
  if (!existsSync(join(dir, 'corpus.json'))) return null;
  const { episodes } = await readCorpus(dir, { subjects: ['s1', 's2'] });
  const cache = new FeatureCache(join(REPO, 'data/cache/features'));
  const features = episodes.map((ep) => {
    const hit = cache.get(ep);
    if (hit) return hit;
    const f = extractFeatures(ep.audio);
    cache.set(ep, f);
    return f;
  });
  return { episodes, features };
}

function denseTransmat(p: LhmmParams): number[][] {
  const A = Array.from({ length: p.nStates }, () => new Array<number>(p.nStates).fill(0));
  p.succ.forEach((row, i) => {
    row.forEach((j, k) => {
      A[i][j] = p.A[i][k];
    });
  });
  return A;
}

const bench: Bench = async ({ quick }) => {
  const figures: BenchFigure[] = [];
  const corpus = await corpusEpisodes();
  if (!corpus) throw new Error('data/corpus is missing: run `npm run corpus` first');
  const { segments } = prepareSegments(corpus.episodes, corpus.features);
  const by = groupSegments(segments);
  const keys = [...by.keys()]
    .filter((k) => by.get(k)!.length >= 3)
    .sort((a, b) => by.get(b)!.length - by.get(a)!.length);
  const used = quick ? keys.slice(4, 8) : keys;
  let frames = 0;
  for (const k of used) for (const s of by.get(k)!) frames += s.motion[0].length;
  const subset = quick
    ? `the 4 largest generators (${frames} frames)`
    : `all ${used.length} trained generators (${frames} frames)`;

  // Training time per model type, as the train CLI does it (one thread here).
  let tL = 0;
  let tT = 0;
  let tC = 0;
  for (const key of used) {
    const segs = by.get(key)!;
    const lh: LhmmParams[] = [];
    const tp: TplhmmParams[] = [];
    tL += (
      await timeIt(() => {
        for (let c = 0; c < 6; c++)
          lh.push(
            fitStreamLhmm(
              segs.map((s) => s.motion[c]),
              templatesFor(false),
              { maxIter: 40, screenIter: 10 },
            ).params,
          );
      })
    ).seconds;
    tT += (
      await timeIt(() => {
        for (let c = 0; c < 6; c++)
          tp.push(
            trainTplhmm(
              tplhmmFromLhmm(lh[c], CONTEXT_DIM),
              segs.map((s) => ({ y: s.motion[c], phi: s.phi })),
              { maxIter: 15, newtonIter: 2 },
            ).params,
          );
      })
    ).seconds;
    tC += (
      await timeIt(() =>
        trainCoupled(initCoupled(tp), coupledSequences(segs), {
          rng: new Rng(1).fork(key),
          iterations: 10,
          samples: 20,
          samplesMin: 5,
          burnIn: 20,
        }),
      )
    ).seconds;
  }
  // The train CLI's per-generator pipeline without the coupled model: LHMM and TPLHMM as above plus the
  // validation (leave-one-subject-out) of the duration prior and of the slope ridge (validation.ts).
  let tV = 0;
  for (const key of used)
    tV += (await timeIt(() => trainGeneratorModels(key, by.get(key)!, { seed: 1, skipCoupled: true })))
      .seconds;
  for (const [id, label, v] of [
    ['validated', 'LHMM + TPLHMM with validated duration prior and slope ridge (train CLI pipeline)', tV],
    ['lhmm', 'LHMM (6 streams, template choice + Baum-Welch)', tL],
    ['tplhmm', 'TPLHMM (6 streams, GEM from the LHMM)', tT],
    ['ctplhmm', 'CTPLHMM (MCEM from the TPLHMMs)', tC],
  ] as const)
    figures.push({
      id: `models.train.${id}.seconds${quick ? '.quick' : ''}`,
      label: `train ${label} on ${subset}`,
      value: v,
      unit: 's',
      better: 'lower',
    });

  // Synthesis speed: tests/bench/synthesis.bench.ts (`npm run bench -- synthesis`).

  // Baum-Welch vs hmmlearn: the largest generator's torso pitch, template sine8x5, transitions only.
  const key = keys[0];
  const ys = by.get(key)!.map((s) => s.motion[3]);
  const { lo, hi } = streamRange(ys);
  const init = lhmmFromTemplate(sineTemplate(8, 5), lo, hi);
  const nIter = quick ? 10 : 30;
  const ours = await timeIt(
    () =>
      trainLhmm(init, ys, {
        maxIter: nIter,
        tol: Number.NEGATIVE_INFINITY,
        minProb: 0,
        maxBack: 1,
        minNext: 0,
        learnPi: false,
      }),
    3,
  );
  const missing = ensurePythonModules('hmmlearn, numpy', ['hmmlearn', 'numpy']);
  let note: string;
  let baseline: BenchFigure['baseline'];
  let nFrames = 0;
  for (const y of ys) nFrames += y.length;
  if (missing) note = `hmmlearn baseline skipped: ${missing}`;
  else {
    const dir = join(tmpdir(), 'laughmotion-bench');
    mkdirSync(dir, { recursive: true });
    const job = join(dir, 'hmmlearn-job.json');
    writeFileSync(
      job,
      JSON.stringify({
        means: init.means,
        sds: init.sds,
        startprob: init.pi,
        transmat: denseTransmat(init),
        sequences: ys.map((y) => Array.from(y)),
        nIter,
      }),
    );
    const runs = [0, 1, 2].map(() =>
      JSON.parse(
        execFileSync(PY, [join(REPO, 'tests/bench/hmmlearn_reference.py'), job], {
          maxBuffer: 1 << 26,
        }).toString(),
      ),
    );
    const ref = runs.reduce((a, b) => (b.seconds < a.seconds ? b : a));
    const h = ours.result.history;
    let maxRel = 0;
    for (let k = 0; k < Math.min(h.length - 1, ref.history.length); k++)
      maxRel = Math.max(maxRel, Math.abs(h[k] - ref.history[k]) / Math.abs(ref.history[k]));
    const finalRel = Math.abs(ours.result.logLik - ref.finalLogLik) / Math.abs(ref.finalLogLik);
    maxRel = Math.max(maxRel, finalRel);
    let maxA = 0;
    const dense = denseTransmat(ours.result.params);
    for (let i = 0; i < dense.length; i++)
      for (let j = 0; j < dense.length; j++)
        maxA = Math.max(maxA, Math.abs(dense[i][j] - ref.transmat[i][j]));
    baseline = { label: `hmmlearn ${ref.implementation}`, value: ref.seconds };
    note = `${key} torso_pitch, ${ys.length} sequences / ${nFrames} frames, N = 8, ${nIter} iterations: max relative LL difference ${maxRel.toExponential(2)} (${maxRel < 1e-6 ? 'agree to 1e-6' : 'DISAGREE'}), final LL ours ${ours.result.logLik.toFixed(6)} vs hmmlearn ${ref.finalLogLik.toFixed(6)}, max |a_ij difference| ${maxA.toExponential(2)}`;
    figures.push({
      id: 'models.hmmlearn.maxRelLL',
      label: 'Baum-Welch LL agreement with hmmlearn (max relative difference over iterations)',
      value: maxRel,
      unit: '',
      better: 'lower',
    });
  }
  figures.push({
    id: `models.baumwelch.seconds${quick ? '.quick' : ''}`,
    label: `Baum-Welch, constrained LHMM, ${nIter} iterations`,
    value: ours.seconds,
    unit: 's',
    better: 'lower',
    baseline,
    note,
  });
  return figures;
};
export default bench;

/**
 * `npm run report:planner -- [--model models/planner.json] [--corpus data/corpus]
 *     [--real ../shared/real-laughs/avlc-sequences.json] [--seeds 200] [--levels 0.2,0.5,0.8,mixed]
 *     [--roundtrip 20] [--phones models/phones.onnx] [--out reports/planner/report.json]`
 *
 * The laugh planner's checks: for each intensity level (default: the model's level centres, and
 * intensities drawn uniformly per laugh, `mixed`), `seeds` plans (durations drawn from the
 * corpus's episode durations) against the corpus and the five real AVLaughterCycle laughs: phone shares
 * (by merged-run count, laugh-statistics.ts), vowel-onset rate inside bouts, bout and inner-silence
 * durations (bouts.ts, the model's pause threshold; two-sample KS); the trends with intensity (pulse
 * rate, pitch, energy); and the round trip of `roundtrip` plans per level through the voice and back
 * through laughmotion's own analysis (Praat pitch and intensity; the shipped transcriber).
 * The corpus is SIMULATED (npm run corpus); every corpus figure is labelled so.
 */
import { readFileSync } from 'node:fs';
import { mkdir, writeFile } from 'node:fs/promises';
import path from 'node:path';
import { parseArgs } from 'node:util';
import { extractFeatures } from '../analysis/features.ts';
import { type Phone, PHONES } from '../core/phonemes.ts';
import { Rng } from '../core/prng.ts';
import type { PhoneSegment } from '../core/types.ts';
import { ksTwoSample } from '../evaluation/stats/ks-test.ts';
import { boutStructure, mergeRuns } from '../planner/bouts.ts';
import { readPlannerCorpus } from '../planner/node/planner-corpus.ts';
import { type LaughPlan, planLaugh } from '../planner/plan-laugh.ts';
import { type PlannerModel, parsePlannerModel } from '../planner/planner-model.ts';
import { renderLaughAudio } from '../planner/render-laugh-audio.ts';
import { trainPlanner } from '../planner/train-planner.ts';
import { parseAvlcSequences } from '../transcription/avlc.ts';
import { frameAccuracy, frameLabels } from '../transcription/evaluate-transcription.ts';
import {
  type LaughStats,
  laughStatistics,
  MAX_SYLLABLE_INTERVAL,
  NUCLEI,
} from '../transcription/laugh-statistics.ts';
import { median } from '../core/median.ts';

interface SetStats {
  stats: LaughStats;
  bouts: number[];
  silences: number[];
}

function setStats(set: readonly (readonly PhoneSegment[])[], pauseThresholdS: number): SetStats {
  const bouts: number[] = [];
  const silences: number[] = [];
  for (const phones of set) {
    const b = boutStructure(phones, pauseThresholdS);
    for (const x of b.bouts) bouts.push(x.end - x.start);
    silences.push(...b.innerSilences);
  }
  return { stats: laughStatistics(set), bouts, silences };
}

function compare(gen: SetStats, ref: SetStats) {
  const shares = PHONES.map((l) => ({
    label: l,
    gen: 100 * (gen.stats.byLabel[l]?.share ?? 0),
    ref: 100 * (ref.stats.byLabel[l]?.share ?? 0),
  }));
  const maxShareDiff = Math.max(...shares.map((s) => Math.abs(s.gen - s.ref)));
  return {
    maxShareDiffPoints: maxShareDiff,
    worstLabel: shares.reduce((a, b) => (Math.abs(b.gen - b.ref) > Math.abs(a.gen - a.ref) ? b : a)).label,
    rateGenHz: gen.stats.syllableRateHz,
    rateRefHz: ref.stats.syllableRateHz,
    rateRelDiff: gen.stats.syllableRateHz / ref.stats.syllableRateHz - 1,
    boutKs: ksTwoSample(gen.bouts, ref.bouts),
    silenceKs: ksTwoSample(gen.silences, ref.silences),
    boutMedian: [median(gen.bouts), median(ref.bouts)],
    silenceMedian: [median(gen.silences), median(ref.silences)],
    shares,
  };
}

function contourStats(plans: readonly LaughPlan[]) {
  const f0: number[] = [];
  const db: number[] = [];
  for (const p of plans) {
    const fps = p.features.fps;
    for (const ph of p.phones) {
      if (ph.label === 'sil') continue;
      for (let k = Math.round(ph.start * fps); k < Math.round(ph.end * fps); k++) {
        if (p.features.pitchHz[k] > 0) f0.push(p.features.pitchHz[k]);
        db.push(p.features.energyDb[k]);
      }
    }
  }
  return { medianF0Hz: median(f0), medianEnergyDb: median(db) };
}

async function roundTrip(
  model: PlannerModel,
  plans: readonly LaughPlan[],
  phonesModel: string | null,
  passes: number,
) {
  const pitchErr: number[] = [];
  const energyErr: number[] = [];
  const acc: number[] = [];
  let planned = 0;
  let both = 0;
  const pm = phonesModel
    ? await (await import('../transcription/node/load-model-file.ts')).loadPhoneModelFile(phonesModel)
    : null;
  const { transcribe } = await import('../transcription/transcribe.ts');
  try {
    for (const plan of plans) {
      const { audio } = renderLaughAudio(plan, { calibrationPasses: passes });
      const f = extractFeatures(audio);
      const n = Math.min(f.pitchHz.length, plan.features.pitchHz.length);
      for (let k = 0; k < n; k++) {
        const a = plan.features.pitchHz[k];
        const b = f.pitchHz[k];
        if (a > 0) planned++;
        if (a > 0 && b > 0) {
          both++;
          pitchErr.push(Math.abs(b - a) / a);
        }
        energyErr.push(Math.abs(f.energyDb[k] - plan.features.energyDb[k]));
      }
      if (pm) {
        const hyp = await transcribe(audio, pm, { acoustic: f });
        const nF = Math.round(plan.duration * model.fps);
        acc.push(frameAccuracy(frameLabels(plan.phones, nF, model.fps), frameLabels(hyp, nF, model.fps)));
      }
    }
  } finally {
    await pm?.classifier.release();
  }
  return {
    pitchMedianRelErr: median(pitchErr),
    pitchP90RelErr: [...pitchErr].sort((a, b) => a - b)[Math.floor(0.9 * (pitchErr.length - 1))],
    plannedVoicedFramesFoundVoiced: both / planned,
    energyMedianAbsErrDb: median(energyErr),
    transcriberFrameAccuracy: acc.length ? acc.reduce((a, b) => a + b, 0) / acc.length : Number.NaN,
  };
}

/**
 * The corpus's bouts by intensity level, ranked as the trainer ranks them (train-planner.ts): a bout's
 * mean non-silent energy, ranked within its speaker, binned into the model's levels; with the
 * vowel-onset intervals inside each bout, and the phone shares of each level (merged runs; a run
 * outside bouts counts for the next bout's level, after the last bout for the previous one's, as the
 * trainer assigns them).
 */
function levelBouts(episodes: Awaited<ReturnType<typeof readPlannerCorpus>>, model: PlannerModel) {
  const bouts: { subject: string; dur: number; energy: number; intervals: number[]; level: number }[] = [];
  // Per episode: its merged runs and, per run, the index of its bout in `bouts` (-1 outside bouts).
  const episodeRuns: { labels: Phone[]; bout: number[] }[] = [];
  for (const e of episodes) {
    const fps = e.features.fps;
    const runs = mergeRuns(e.phones);
    const first = bouts.length;
    const structure = boutStructure(e.phones, model.pauseThresholdS).bouts;
    episodeRuns.push({
      labels: runs.map((r) => r.label),
      bout: runs.map((r) => {
        const b = structure.findIndex((x) => r.start >= x.start - 1e-9 && r.end <= x.end + 1e-9);
        return b < 0 ? -1 : first + b;
      }),
    });
    for (const b of structure) {
      let sum = 0;
      let n = 0;
      const onsets: number[] = [];
      for (const p of runs) {
        if (p.start < b.start - 1e-9 || p.end > b.end + 1e-9 || p.label === 'sil') continue;
        if (NUCLEI.has(p.label)) onsets.push(p.start);
        for (let k = Math.round(p.start * fps); k < Math.round(p.end * fps); k++) {
          sum += e.features.energyDb[k];
          n++;
        }
      }
      const intervals = onsets
        .slice(1)
        .map((t, i) => t - onsets[i])
        .filter((d) => d < MAX_SYLLABLE_INTERVAL);
      bouts.push({
        subject: e.subject,
        dur: b.end - b.start,
        energy: n ? sum / n : Number.NEGATIVE_INFINITY,
        intervals,
        level: 0,
      });
    }
  }
  const out = Array.from({ length: model.levels }, () => ({
    bouts: [] as number[],
    intervals: [] as number[],
    runs: new Map<Phone, number>(),
    nRuns: 0,
  }));
  for (const s of new Set(bouts.map((b) => b.subject))) {
    const mine = bouts.filter((b) => b.subject === s).sort((a, b) => a.energy - b.energy);
    mine.forEach((b, r) => {
      const k = Math.min(model.levels - 1, Math.floor(((r + 0.5) / mine.length) * model.levels));
      out[k].bouts.push(b.dur);
      out[k].intervals.push(...b.intervals);
      b.level = k;
    });
  }
  for (const { labels, bout } of episodeRuns) {
    const level = bout.map((b) => (b >= 0 ? bouts[b].level : -1));
    for (let i = level.length - 2; i >= 0; i--) if (level[i] < 0) level[i] = level[i + 1];
    for (let i = 1; i < level.length; i++) if (level[i] < 0) level[i] = level[i - 1];
    labels.forEach((l, i) => {
      if (level[i] < 0) return;
      const o = out[level[i]];
      o.runs.set(l, (o.runs.get(l) ?? 0) + 1);
      o.nRuns++;
    });
  }
  return out;
}

/**
 * The honest check of a model whose chain pools the real laughs: for each real laugh, the planner
 * retrained without it (same corpus, same share), its plans' phone shares weighted by the left-out
 * laugh's run count, pooled over the laughs, against the real laughs' shares: every real laugh is
 * compared with plans of a model that did not see it.
 */
function leaveOneOut(
  model: PlannerModel,
  corpusEps: Awaited<ReturnType<typeof readPlannerCorpus>>,
  laughs: readonly PhoneSegment[][],
  levels: readonly (number | 'mixed')[],
  planSet: (m: PlannerModel, u: number | 'mixed') => LaughPlan[],
) {
  const share = model.training.real?.share ?? 0;
  const realShares = laughStatistics(laughs).byLabel;
  const folds = laughs.map((_, i) =>
    trainPlanner(corpusEps, {
      levels: model.levels,
      source: model.training.source,
      real: { sequences: laughs.filter((_, j) => j !== i), share, source: 'real laughs but one' },
    }),
  );
  const weights = laughs.map((l) => mergeRuns(l).length);
  const total = weights.reduce((a, b) => a + b, 0);
  const out: Record<string, { maxShareDiffPoints: number; worstLabel: Phone }> = {};
  console.log(`\nleave one real laugh out (${laughs.length} retrained planners, share ${share}):`);
  for (const u of levels) {
    const shares = new Map<Phone, number>();
    folds.forEach((m, i) => {
      const by = laughStatistics(planSet(m, u).map((p) => p.phones)).byLabel;
      for (const l of PHONES)
        shares.set(l, (shares.get(l) ?? 0) + (weights[i] / total) * (by[l]?.share ?? 0));
    });
    const diffs = PHONES.map((l) => ({
      label: l,
      d: 100 * Math.abs((shares.get(l) ?? 0) - (realShares[l]?.share ?? 0)),
    }));
    const worst = diffs.reduce((a, b) => (b.d > a.d ? b : a));
    out[String(u)] = { maxShareDiffPoints: worst.d, worstLabel: worst.label };
    console.log(
      `  intensity ${u === 'mixed' ? 'uniform' : u}: max phone-share difference vs the left-out real laughs ${f2(worst.d, 1)} points (${worst.label}); ` +
        `fricative ${f2(100 * (shares.get('fricative') ?? 0), 1)}%, a ${f2(100 * (shares.get('a') ?? 0), 1)}%`,
    );
  }
  return out;
}

const f2 = (x: number, d = 2) => (Number.isFinite(x) ? x.toFixed(d) : 'n/a');

async function main(): Promise<void> {
  const { values } = parseArgs({
    options: {
      model: { type: 'string', default: 'models/planner.json' },
      corpus: { type: 'string', default: 'data/corpus' },
      real: { type: 'string', default: '../shared/real-laughs/avlc-sequences.json' },
      seeds: { type: 'string', default: '200' },
      levels: { type: 'string' },
      roundtrip: { type: 'string', default: '20' },
      phones: { type: 'string', default: 'models/phones.onnx' },
      out: { type: 'string' },
    },
  });
  const model = parsePlannerModel(readFileSync(values.model, 'utf8'), values.model);
  const seeds = Number(values.seeds);
  // Default: the model's level centres, then intensities drawn uniformly per laugh (the corpus's mix:
  // its bouts are ranked, so their levels are uniform by construction).
  const levels: (number | 'mixed')[] = values.levels
    ? values.levels.split(',').map((x) => (x === 'mixed' ? 'mixed' : Number(x)))
    : [
        ...Array.from({ length: model.levels }, (_, k) => Number(((k + 0.5) / model.levels).toFixed(4))),
        'mixed',
      ];
  const nRound = Number(values.roundtrip);
  const corpusEps = await readPlannerCorpus(values.corpus);
  const corpus = setStats(
    corpusEps.map((e) => e.phones),
    model.pauseThresholdS,
  );
  const realLaughs = parseAvlcSequences(readFileSync(values.real, 'utf8'), values.real).map((l) => l.phones);
  const real = setStats(realLaughs, model.pauseThresholdS);
  const durations = corpusEps.map((e) => e.features.pitchHz.length / e.features.fps);
  const corpusLevels = levelBouts(corpusEps, model);
  console.log(
    `planner ${values.model} (trained on ${model.training.source}: ${model.training.episodes} episodes, SIMULATED); ` +
      `pause threshold ${model.pauseThresholdS.toFixed(3)} s; ${seeds} seeds per level; durations drawn from the corpus's episodes`,
  );
  console.log(
    `corpus (simulated): rate ${f2(corpus.stats.syllableRateHz)} Hz, ${corpus.bouts.length} bouts, median bout ${f2(median(corpus.bouts), 3)} s, median inner silence ${f2(median(corpus.silences), 3)} s`,
  );
  console.log(
    `real AVLC (5 laughs): rate ${f2(real.stats.syllableRateHz)} Hz, ${real.bouts.length} bouts, median bout ${f2(median(real.bouts), 3)} s, median inner silence ${f2(median(real.silences), 3)} s`,
  );
  const report: Record<string, unknown> = { model: values.model, seeds, levels: {} };
  const trend: { level: number; rate: number; f0: number; db: number }[] = [];
  // The plans of a level: durations drawn from the corpus's episodes, the same for every model.
  const planSet = (m: PlannerModel, u: number | 'mixed') => {
    const dRng = new Rng('durations').fork(String(u));
    const uRng = new Rng('intensities');
    return Array.from({ length: seeds }, (_, s) =>
      planLaugh(m, {
        duration: durations[dRng.int(durations.length)],
        intensity: u === 'mixed' ? uRng.next() : u,
        seed: s + 1,
      }),
    );
  };
  const pooledReal = model.training.real;
  if (pooledReal)
    console.log(
      `the phone chain pools ${pooledReal.laughs} real laughs (${pooledReal.source}) at share ${pooledReal.share} of every level's counts: ` +
        'the comparison with the real laughs is partly in-sample (see the leave-one-real-laugh-out check at the end)',
    );
  for (const u of levels) {
    const plans = planSet(model, u);
    const gen = setStats(
      plans.map((p) => p.phones),
      model.pauseThresholdS,
    );
    const vsCorpus = compare(gen, corpus);
    const vsReal = compare(gen, real);
    const contours = contourStats(plans);
    if (u !== 'mixed')
      trend.push({
        level: u,
        rate: gen.stats.syllableRateHz,
        f0: contours.medianF0Hz,
        db: contours.medianEnergyDb,
      });
    console.log(`\nintensity ${u === 'mixed' ? 'uniform in [0, 1] per laugh' : u}:`);
    for (const [name, c] of [
      ['corpus (simulated)', vsCorpus],
      ['real AVLC', vsReal],
    ] as const)
      console.log(
        `  vs ${name}: max phone-share difference ${f2(c.maxShareDiffPoints, 1)} points (${c.worstLabel}); ` +
          `vowel-onset rate ${f2(c.rateGenHz)} vs ${f2(c.rateRefHz)} Hz (${f2(100 * c.rateRelDiff, 1)}%); ` +
          `bouts KS D=${f2(c.boutKs.d, 3)} p=${f2(c.boutKs.p, 3)} (median ${f2(c.boutMedian[0], 3)} vs ${f2(c.boutMedian[1], 3)} s, n=${c.boutKs.n1}/${c.boutKs.n2}); ` +
          `inner silences KS D=${f2(c.silenceKs.d, 3)} p=${f2(c.silenceKs.p, 3)} (median ${f2(c.silenceMedian[0], 3)} vs ${f2(c.silenceMedian[1], 3)} s, n=${c.silenceKs.n1}/${c.silenceKs.n2})`,
      );
    console.log(
      `  shares (plan / corpus / real, %): ${vsCorpus.shares
        .filter((s) => s.gen > 0 || s.ref > 0)
        .map(
          (s) =>
            `${s.label} ${f2(s.gen, 1)}/${f2(s.ref, 1)}/${f2(vsReal.shares[PHONES.indexOf(s.label)].ref, 1)}`,
        )
        .join(', ')}`,
    );
    const entry: Record<string, unknown> = { vsCorpus, vsReal, contours };
    if (u !== 'mixed') {
      const k = Math.min(model.levels - 1, Math.floor(u * model.levels));
      const ref = corpusLevels[k];
      const genIntervals = gen.stats.syllableIntervals;
      const shareDiffs = PHONES.map((l) => ({
        label: l,
        diff: 100 * ((gen.stats.byLabel[l]?.share ?? 0) - (ref.runs.get(l) ?? 0) / ref.nRuns),
      }));
      const worst = shareDiffs.reduce((a, b) => (Math.abs(b.diff) > Math.abs(a.diff) ? b : a));
      const c = {
        level: k,
        boutKs: ksTwoSample(gen.bouts, ref.bouts),
        rateGenHz: 1 / median(genIntervals),
        rateRefHz: 1 / median(ref.intervals),
        maxShareDiffPoints: Math.abs(worst.diff),
        worstLabel: worst.label,
        shares: PHONES.map((l) => ({ label: l, ref: (100 * (ref.runs.get(l) ?? 0)) / ref.nRuns })),
      };
      entry.vsCorpusLevel = c;
      console.log(
        `  vs the corpus's level-${k} bouts (simulated, ranked as in training): bouts KS D=${f2(c.boutKs.d, 3)} p=${f2(c.boutKs.p, 3)} ` +
          `(median ${f2(median(gen.bouts), 3)} vs ${f2(median(ref.bouts), 3)} s, n=${c.boutKs.n1}/${c.boutKs.n2}); ` +
          `vowel-onset rate ${f2(c.rateGenHz)} vs ${f2(c.rateRefHz)} Hz (${f2(100 * (c.rateGenHz / c.rateRefHz - 1), 1)}%); ` +
          `max phone-share difference ${f2(c.maxShareDiffPoints, 1)} points (${c.worstLabel}; the level's fricative ${f2(c.shares[PHONES.indexOf('fricative')].ref, 1)}%)`,
      );
    }
    if (nRound > 0) {
      const sub = plans.slice(0, nRound);
      const rt = await roundTrip(model, sub, values.phones || null, 2);
      const raw = await roundTrip(model, sub, null, 0);
      entry.roundTrip = rt;
      entry.roundTripUncalibrated = raw;
      console.log(
        `  round trip (${sub.length} plans, default voice, 44.1 kHz): Praat pitch median rel. error ${f2(100 * rt.pitchMedianRelErr)}% ` +
          `(p90 ${f2(100 * rt.pitchP90RelErr)}%, ${f2(100 * rt.plannedVoicedFramesFoundVoiced, 1)}% of planned voiced frames found voiced); ` +
          `energy median |error| ${f2(rt.energyMedianAbsErrDb)} dB (voice levels without calibration: ${f2(raw.energyMedianAbsErrDb)} dB); ` +
          `transcriber frame accuracy ${f2(rt.transcriberFrameAccuracy, 3)}`,
      );
    }
    (report.levels as Record<string, unknown>)[String(u)] = entry;
  }
  console.log('\ntrend with intensity (plans):');
  for (const t of trend)
    console.log(
      `  ${t.level}: vowel-onset rate ${f2(t.rate)} Hz, median voiced F0 ${f2(t.f0, 1)} Hz, median non-silent energy ${f2(t.db, 1)} dB`,
    );
  const mono = (key: 'rate' | 'f0' | 'db') => trend.every((t, i) => i === 0 || t[key] > trend[i - 1][key]);
  console.log(`  increasing: pulse rate ${mono('rate')}, pitch ${mono('f0')}, energy ${mono('db')}`);
  report.trend = trend;
  if (pooledReal) report.leaveOneRealLaughOut = leaveOneOut(model, corpusEps, realLaughs, levels, planSet);
  if (values.out) {
    await mkdir(path.dirname(values.out), { recursive: true });
    await writeFile(values.out, `${JSON.stringify(report, null, 1)}\n`);
    console.log(`wrote ${values.out}`);
  }
}

main().catch((e) => {
  console.error(`report:planner: ${(e as Error).message}`);
  process.exit(1);
});

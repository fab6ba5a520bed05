/**
 * The objective evaluation (paper section 4.1 and beyond), DOM-free: the CLI, the bench and the demo
 * page call `evaluate` with episodes, their audio features and a `ModelAccess` (synthesis + the LHMMs
 * for decoding), and get back one plain-JSON result (evaluation-result.ts).
 */
import { Rng } from '../core/prng.ts';
import { N_STREAMS, STREAMS } from '../core/streams.ts';
import type { AudioFeatures, Episode, Motion } from '../core/types.ts';
import { BASELINES, meanPose, oscillatorMotion, otherEpisodeMotion, stillMotion } from './baselines.ts';
import { beyondPaper } from './beyond-paper.ts';
import { discrimination } from './discrimination.ts';
import { computeDiagnostics } from './evaluation-diagnostics.ts';
import {
  DEFAULT_OPTIONS,
  type EvaluationOptions,
  type EvaluationResult,
  type FigureEpisode,
  type ModelAccess,
  type ModelName,
  type SystemName,
} from './evaluation-result.ts';
import { PEAK_LAG_SECONDS, PULSE_BAND, vowelOnsets } from './laugh-metrics.ts';
import {
  DEFAULT_CRITERIA,
  type LaughSystem,
  type LaughVerdict,
  laughSystem,
  laughVerdict,
} from './laugh-verdict.ts';
import { laughMotion, MotionStats } from './motion-metrics.ts';
import type { PtRule } from './periodicity-transform.ts';
import {
  type DependencySegment,
  type DependencySummary,
  type GeneratorDependency,
  streamDependency,
  summarizeDependency,
} from './stream-dependency.ts';
import {
  analyseMotion,
  type EpisodeErrors,
  episodeErrors,
  PAPER_TABLE1,
  type RealizationFeatures,
  type RealizationSet,
  realizations,
  subjectMeans,
} from './table1.ts';
import { table1Results } from './table1-results.ts';

export * from './evaluation-result.ts';

function now(): number {
  return typeof performance !== 'undefined' ? performance.now() : Date.now();
}

/** Runs the whole evaluation. Deterministic for given inputs and options. */
export function evaluate(
  episodes: readonly Episode[],
  features: readonly AudioFeatures[],
  access: ModelAccess,
  options: Partial<EvaluationOptions> = {},
): EvaluationResult {
  const opts: EvaluationOptions = { ...DEFAULT_OPTIONS, ...options };
  const log = opts.onProgress ?? (() => {});
  const timings: Record<string, number> = {};
  if (episodes.length === 0) throw new Error('evaluate: no test episodes');
  const fps = episodes[0].motion.fps;
  const t0 = now();

  // Realizations and real features per rule.
  const sets: RealizationSet[] = episodes.map((ep) =>
    realizations(ep.phones, ep.motion.streams[0].length, ep.motion.fps, opts.window),
  );
  const pt = (rule: PtRule) => ({ rule, fMin: opts.fMin, fMax: opts.fMax, linearDetrend: true });
  const realFeat = new Map<PtRule, RealizationFeatures[][]>();
  // Motion only: the primary rule alone, for the oscillator baseline's parameters.
  for (const rule of opts.motionOnly ? opts.ptRules.slice(0, 1) : opts.ptRules) {
    realFeat.set(
      rule,
      episodes.map((ep, i) => analyseMotion(ep.motion, sets[i], pt(rule))),
    );
  }
  timings.realAnalysis = (now() - t0) / 1000;
  const primary = realFeat.get(opts.ptRules[0])!;
  let noPeriod = 0;
  for (const ep of primary)
    for (const r of ep) for (let c = 0; c < N_STREAMS; c++) if (!(r.f[c] > 0)) noPeriod++;

  // Baseline parameters: from the training subjects' real motion when given, else the test episodes'
  // (oracle statistics, see baselines.ts); the same PT extraction as Table 1's primary rule.
  const baseFrom = opts.baselineFrom?.episodes;
  const basePrimary = baseFrom
    ? baseFrom.map((ep) =>
        analyseMotion(
          ep.motion,
          realizations(ep.phones, ep.motion.streams[0].length, ep.motion.fps, opts.window),
          pt(opts.ptRules[0]),
        ),
      )
    : primary;
  const pose = meanPose((baseFrom ?? episodes).map((e) => e.motion));
  const subj = subjectMeans(basePrimary);

  // Synthesize every system once per seed and output; analyse for each rule; accumulate metrics.
  const systems: SystemName[] = [...opts.models, ...BASELINES];
  const errors = new Map<string, EpisodeErrors[][]>(); // `${rule}|${output}|${system}` -> [seed][episode]
  const stats = new Map<string, MotionStats[]>(); // `${output}|${system}` -> [seed]
  const pulseOpts = { shifts: opts.pulseShifts };
  const newStats = () => new MotionStats(fps, opts.maxLagSeconds, pulseOpts);
  // Each episode's onsets and chance-shift Rng, recreated per system so all are scored on the same shifts.
  const onsets = episodes.map((ep) => vowelOnsets(ep.phones));
  const pulse = (i: number) => ({
    onsets: onsets[i],
    rng: new Rng(opts.pulseSeed).fork(`pulse:${episodes[i].subject}/${episodes[i].id}`),
  });
  const realStats = newStats();
  for (const [i, ep] of episodes.entries()) realStats.add(ep.motion, features[i], pulse(i));
  const figureIdx = pickFigureEpisodes(episodes, opts.figureEpisodes);
  const figures: FigureEpisode[] = figureIdx.map((i) => ({
    id: `${episodes[i].subject}/${episodes[i].id}`,
    phones: episodes[i].phones.map((p) => ({
      label: p.label,
      intensity: p.intensity,
      start: p.start,
      end: p.end,
    })),
    fps,
    streams: ['torso_pitch', 'head_pitch'],
    real: ['torso_pitch', 'head_pitch'].map((s) =>
      Array.from(episodes[i].motion.streams[STREAMS.indexOf(s as never)]),
    ),
    synth: {},
  }));
  const synthMotions = new Map<string, Motion[]>(); // for the synthetic dependency test (first seed)
  const tSynth = now();
  let last = now();
  const tick = (stage: string) => {
    const t = now();
    timings[stage] = (timings[stage] ?? 0) + (t - last) / 1000;
    last = t;
  };
  for (const output of opts.outputs) {
    for (const system of systems) {
      const isBaseline = (BASELINES as readonly string[]).includes(system);
      if (isBaseline && output !== opts.outputs[0]) continue; // baselines do not depend on the output mode
      const seeds = system === 'still' || system === 'otherEpisode' ? [opts.seeds[0]] : opts.seeds;
      const seedStats: MotionStats[] = [];
      for (const seed of seeds) {
        log(`synthesize and analyse ${system} (${output}) seed ${seed}`);
        const motions = episodes.map((ep, i) => {
          const n = ep.motion.streams[0].length;
          if (system === 'still') return stillMotion(pose, n, fps);
          if (system === 'otherEpisode')
            return otherEpisodeMotion(episodes[(i + 1) % episodes.length].motion, n);
          if (system === 'oscillator') {
            return oscillatorMotion(
              pose,
              subj.f,
              subj.a,
              n,
              fps,
              new Rng(seed).fork(`oscillator:${ep.subject}/${ep.id}`),
            );
          }
          return fitLength(access.synthesize(ep, features[i], system as ModelName, seed, output), n);
        });
        if (!isBaseline && seed === opts.seeds[0] && output === opts.outputs[0]) {
          synthMotions.set(system, motions);
          for (const [k, i] of figureIdx.entries()) {
            figures[k].synth[system as ModelName] = figures[k].streams.map((s) =>
              Array.from(motions[i].streams[STREAMS.indexOf(s as never)]),
            );
          }
        }
        tick('synthesis');
        // Secondary output modes are analysed with the primary PT rule only (the rules differ in cost, not in kind).
        // The faithful mbest is the slowest rule: first seed only (reported with its seed count).
        const rules = opts.motionOnly
          ? []
          : output !== opts.outputs[0]
            ? opts.ptRules.slice(0, 1)
            : opts.ptRules.filter((r, k) => k === 0 || r !== 'mbest' || seed === seeds[0]);
        for (const rule of rules) {
          const key = `${rule}|${output}|${system}`;
          const real = realFeat.get(rule)!;
          const eps = motions.map((m, i) => episodeErrors(real[i], analyseMotion(m, sets[i], pt(rule))));
          const list = errors.get(key) ?? [];
          list.push(eps);
          errors.set(key, list);
        }
        tick('ptAnalysis');
        const st = newStats();
        for (const [i, m] of motions.entries()) st.add(m, features[i], pulse(i));
        seedStats.push(st);
        tick('motionStats');
      }
      stats.set(`${output}|${system}`, seedStats);
    }
  }
  timings.synthesisAndAnalysis = (now() - tSynth) / 1000;

  const table1 = table1Results(opts, systems, errors, realFeat);

  // Stream dependency: the bundle's LHMMs decode the real test-subject motion, then each model's.
  const tDep = now();
  const modelled = (x: Float64Array) => (access.modelledSignal ? access.modelledSignal(x) : x);
  const depSegments = (motions: readonly Motion[]): DependencySegment[] =>
    motions.flatMap((m, i) => {
      const sig = m.streams.map(modelled);
      return sets[i].list.map((r) => ({ key: r.key, streams: sig.map((s) => s.subarray(r.start, r.end)) }));
    });
  const depOpts = { permutations: opts.permutations, minLag: fps, minFrames: opts.dependencyMinFrames };
  let realGens: GeneratorDependency[] = [];
  if (!opts.motionOnly) {
    log(`stream dependency of the real motion (${opts.permutations} circular shifts per pair)`);
    realGens = streamDependency(
      depSegments(episodes.map((e) => e.motion)),
      (k, c) => access.lhmm(k, c),
      new Rng(opts.seeds[0]).fork('dependency:real'),
      depOpts,
    );
  }
  const synthDep: Partial<Record<ModelName, DependencySummary>> = {};
  const synthPerms = Math.min(opts.permutations, 199);
  for (const model of opts.motionOnly ? [] : opts.models) {
    const motions = synthMotions.get(model);
    if (!motions) continue;
    log(`stream dependency of ${model} output`);
    const gens = streamDependency(
      depSegments(motions),
      (k, c) => access.lhmm(k, c),
      new Rng(opts.seeds[0]).fork(`dependency:${model}`),
      { ...depOpts, permutations: synthPerms },
    );
    synthDep[model] = summarizeDependency(gens, synthPerms);
  }
  timings.dependency = (now() - tDep) / 1000;

  const beyond = beyondPaper(opts, systems, stats, realStats);

  // Does the body laugh? The laugh-motion figures per output mode and the done-when verdict.
  const realLaugh = laughMotion(realStats, PEAK_LAG_SECONDS);
  const laugh: EvaluationResult['laugh'] = [];
  const verdict: LaughVerdict[] = [];
  for (const output of opts.outputs) {
    const sysLaugh: Partial<Record<SystemName, LaughSystem>> = {};
    for (const system of systems) {
      const isBaseline = (BASELINES as readonly string[]).includes(system);
      const seedStats = stats.get(`${isBaseline ? opts.outputs[0] : output}|${system}`);
      if (!seedStats) continue;
      sysLaugh[system] = laughSystem(
        realLaugh,
        seedStats.map((s) => laughMotion(s, PEAK_LAG_SECONDS)),
      );
    }
    laugh.push({
      output,
      streams: [...STREAMS],
      band: PULSE_BAND,
      peakLagSeconds: PEAK_LAG_SECONDS,
      real: realLaugh,
      systems: sysLaugh,
    });
    verdict.push(laughVerdict(output, realLaugh, sysLaugh, opts.verdictModels, DEFAULT_CRITERIA));
  }

  const discriminating = discrimination(opts, table1, beyond);
  const diagnostics = computeDiagnostics(episodes, features, sets, access, opts);
  timings.total = (now() - t0) / 1000;

  const { onProgress: _drop, baselineFrom: _from, ...settings } = opts;
  return {
    settings,
    baselineSource: opts.baselineFrom?.label ?? 'the test episodes (oracle statistics)',
    counts: {
      episodes: episodes.length,
      frames: episodes.reduce((a, e) => a + e.motion.streams[0].length, 0),
      realizations: sets.reduce((a, s) => a + s.list.length, 0),
      extendedToWindow: sets.reduce((a, s) => a + s.extended, 0),
      skipped: sets.reduce((a, s) => a + s.skipped, 0),
      realStreamsWithoutPeriod: noPeriod,
    },
    paper: PAPER_TABLE1,
    table1,
    dependency: opts.motionOnly
      ? null
      : {
          real: { summary: summarizeDependency(realGens, opts.permutations), generators: realGens },
          synthetic: synthDep,
          note:
            "States decoded by Viterbi with the bundle's LHMM of each generator and stream, on the signal the " +
            `LHMMs model (${access.modelledSignal ? 'the shake after the posture split' : 'the raw angles'}), ` +
            "each phone realization's own frames, pooled per generator. Real = the test subject's motion; synthetic = " +
            `each model's output (first seed, ${opts.outputs[0]}), permutation test with ${synthPerms} shifts.`,
        },
    beyond,
    laugh,
    verdict,
    discrimination: discriminating,
    figures,
    diagnostics,
    timings,
  };
}

/** Synthesis may round the last frame differently: pad with the last value or cut to n frames. */
function fitLength(m: Motion, n: number): Motion {
  return {
    fps: m.fps,
    streams: m.streams.map((s) => {
      if (s.length === n) return s;
      const out = new Float64Array(n);
      out.set(s.subarray(0, Math.min(n, s.length)));
      for (let i = s.length; i < n; i++) out[i] = s.length ? s[s.length - 1] : 0;
      return out;
    }),
  };
}

/** Up to k episodes of 4-12 s (else the longest ones), spread over the list. */
function pickFigureEpisodes(episodes: readonly Episode[], k: number): number[] {
  const dur = episodes.map((e) => e.motion.streams[0].length / e.motion.fps);
  let idx = dur.flatMap((d, i) => (d >= 4 && d <= 12 ? [i] : []));
  if (idx.length < k)
    idx = dur
      .map((_, i) => i)
      .sort((a, b) => dur[b] - dur[a])
      .slice(0, k)
      .sort((a, b) => a - b);
  if (idx.length <= k) return idx;
  return Array.from({ length: k }, (_, j) => idx[Math.floor(((j + 0.5) * idx.length) / k)]);
}

/**
 * The model bundle: one versioned JSON file holding everything synthesis needs (23 generators, each with
 * one model per registered model kind under the kind's id, models/kinds/), validated on load by a zod
 * schema built from the registry plus the kinds' structural checks, with errors that name the
 * path inside the file, e.g. `generators["a:high"].tplhmm.chains[2].W[3][1]: expected number`.
 * Stored floats are rounded to 6 significant digits (roundBundle); rounding is idempotent, so a loaded
 * bundle saves back to the same text and synthesizes identically.
 */
import { z } from 'zod';
import {
  type AnalysisCheck,
  type AnalysisRecord,
  analysisRecordSchema,
  checkAnalysisRecord,
  currentAnalysisRecord,
} from '../analysis/analysis-record.ts';
import { FormatError } from '../core/errors.ts';
import { MAX_BUNDLE_BYTES, MAX_BUNDLE_FPS, MAX_POSTURE_WINDOW } from '../formats/limits.ts';
import { issuePath, preview, typeName, valueAt } from '../formats/zod-issue.ts';
import { GENERATOR_KEYS, PHONES } from '../core/phonemes.ts';
import { ANGLE_CONVENTION, FPS, STREAMS } from '../core/streams.ts';
import type { FeatureNormalization } from './context-features.ts';
import { POSTURE_WINDOW, type PostureSplit } from './posture.ts';
import { int, lhmmChainSchema, num, checkStreamChains, tplhmmChainSchema } from './kinds/chain-schemas.ts';
import { BUILTIN_MODEL_KINDS, kindParams, modelKinds } from './kinds/index.ts';
import type { CtplhmmParams, LhmmParams, LoopChain, TplhmmParams } from './model-types.ts';

export const BUNDLE_FORMAT = 'laughmotion-bundle';
export const BUNDLE_VERSION = 3;
/**
 * Versions this build reads: 1 (phones synthesized independently), 2 (adds `chainState`) and 3 (adds
 * `sharedCoupling`: a CTPLHMM coupling U stored once for the generators that omit their own).
 */
export const READABLE_BUNDLE_VERSIONS = [1, 2, 3] as const;
/**
 * How synthesis treats a phone boundary. 'restart' (the paper, section 3 "Animation Synthesis"): each
 * segment is drawn on its own. 'carried': the generators of a stream share one chain's states
 * (switching-chains.ts) and the state crosses the boundary; only the transitions change.
 */
export const CHAIN_STATES = ['restart', 'carried'] as const;
export type ChainState = (typeof CHAIN_STATES)[number];
/** The built-in model kinds (models/kinds/); modelKinds() also lists kinds registered later. */
export const MODEL_TYPES = BUILTIN_MODEL_KINDS;
export type ModelType = (typeof MODEL_TYPES)[number];

export interface ModelLogLik {
  /** Training log-likelihood summed over the 6 streams and all segments (ctplhmm: annealed importance sampling). */
  lhmm: number;
  tplhmm: number;
  ctplhmm: number | null;
  /** Frames it was computed on, so figures can be compared per frame. */
  frames: number;
}

export interface GeneratorEntry {
  /** Training data this generator saw (before any fallback). */
  data: { segments: number; frames: number };
  /** When the generator had too little data: the generator whose models are used instead. */
  fallback: { to: string; reason: string } | null;
  /** Mean slow posture per stream (degrees, posture.ts); the models generate the shake around it. */
  posture: number[] | null;
  lhmm: { chains: LhmmParams[]; templates: string[] } | null;
  tplhmm: { chains: TplhmmParams[] } | null;
  ctplhmm: CtplhmmParams | null;
  /**
   * Carried bundles: loop chains of the slow posture band (posture.ts; the stream's posture minus the
   * episode's rest, its mean over silence frames), per stream, trained like the shake chains; synthesis adds
   * their smoothed state means to the rest pose instead of the generators' mean postures. LHMM output uses `lhmm`, the others `tplhmm`.
   */
  sway?: { lhmm: { chains: LhmmParams[] }; tplhmm: { chains: TplhmmParams[] } } | null;
  logLik: ModelLogLik | null;
  /** Models of kinds registered beyond the built-in ones (models/kinds/), under the kind's id. */
  [kind: string]: unknown;
}

export interface Bundle {
  format: typeof BUNDLE_FORMAT;
  version: number;
  fps: number;
  streams: string[];
  angleConvention: Record<string, string>;
  /**
   * Carried bundles: the transitions into t read the audio context of t - lagFrames (delayContext) and,
   * with phoneLagFrames, the generator of the phone at t - phoneLagFrames (the body answers a phone late).
   */
  features: {
    names: string[];
    normalization: FeatureNormalization;
    extractor: string;
    lagFrames?: number;
    phoneLagFrames?: number;
  };
  /** Posture / shake split (posture.ts): centred moving-average window in frames. */
  postureWindow: number;
  /**
   * Carried bundles: the posture / shake split of training was a zero-phase Butterworth low-pass at this
   * cutoff (posture.ts) instead of the posture window's moving averages; absent in older bundles.
   */
  postureSplit?: { lowPassHz: number };
  /** The analysis settings the features were made with (analysis-record.ts); absent in older bundles. */
  analysis?: AnalysisRecord;
  /** Version 1 bundles read as 'restart'. */
  chainState: ChainState;
  phones: string[];
  generators: Record<string, GeneratorEntry>;
  provenance: {
    corpus: { name: string | null; seed: number | null; path: string | null };
    trainingSubjects: string[];
    seed: number;
    quick: boolean;
    gitCommit: string | null;
    date: string;
    trainingSeconds: number;
    finalLogLik: Record<string, ModelLogLik | null>;
    heldOut?: { subjects: string[]; frames: number; logLik: Record<ModelType, number | null> } | null;
    /** The sway chains' variance calibration (synthesis/sway-calibration.ts), baked into their emissions. */
    swayCalibration?: {
      method: string;
      subjects: string[];
      gains: { lhmm: number[]; tplhmm: number[] };
    };
    notes: string[];
  };
}

const logLikSchema = z.object({ lhmm: num, tplhmm: num, ctplhmm: num.nullable(), frames: int.min(0) });
const swayKinds = { lhmm: lhmmChainSchema, tplhmm: tplhmmChainSchema } as const;
/** A generator entry: its data, fallback, posture, sway chains, and one field per registered model kind. */
function generatorSchema() {
  return z.object({
    data: z.object({ segments: int.min(0), frames: int.min(0) }),
    fallback: z.object({ to: z.string(), reason: z.string() }).nullable(),
    posture: z.array(num).nullable(),
    ...Object.fromEntries(modelKinds().map((k) => [k.id, k.schema])),
    sway: z
      .object({
        lhmm: z.object({ chains: z.array(swayKinds.lhmm) }),
        tplhmm: z.object({ chains: z.array(swayKinds.tplhmm) }),
      })
      .nullable()
      .optional(),
    logLik: logLikSchema.nullable(),
  });
}
const normalizationSchema = z.object({
  names: z.array(z.string()),
  log2f0Mean: num,
  log2f0Sd: num,
  energyFloorDb: num,
  energyMean: num,
  energySd: num,
  dLog2f0Sd: num,
  dEnergySd: num,
  voicedMean: num,
  voicedSd: num,
  clip: num,
});
const bundleSchema = () =>
  z.object({
    format: z.literal(BUNDLE_FORMAT),
    version: z.union(READABLE_BUNDLE_VERSIONS.map((v) => z.literal(v))),
    chainState: z.enum(CHAIN_STATES).optional(),
    // Bounded: synthesis allocates duration x fps frames.
    fps: num.refine((v) => v > 0 && v <= MAX_BUNDLE_FPS, `a frame rate in (0, ${MAX_BUNDLE_FPS}]`),
    streams: z.array(z.string()),
    angleConvention: z.record(z.string(), z.string()),
    features: z.object({
      names: z.array(z.string()),
      normalization: normalizationSchema,
      extractor: z.string(),
      lagFrames: int.min(0).max(250).optional(),
      phoneLagFrames: int.min(0).max(250).optional(),
    }),
    phones: z.array(z.string()),
    // Bounded: synthesis cost grows with the window.
    postureWindow: int.min(1).max(MAX_POSTURE_WINDOW),
    postureSplit: z.object({ lowPassHz: num }).optional(),
    analysis: analysisRecordSchema.optional(),
    generators: z.record(z.string(), generatorSchema()),
    provenance: z.object({
      corpus: z.object({ name: z.string().nullable(), seed: num.nullable(), path: z.string().nullable() }),
      trainingSubjects: z.array(z.string()),
      seed: num,
      quick: z.boolean(),
      gitCommit: z.string().nullable(),
      date: z.string(),
      trainingSeconds: num,
      finalLogLik: z.record(z.string(), logLikSchema.nullable()),
      heldOut: z
        .object({
          subjects: z.array(z.string()),
          frames: int.min(0),
          logLik: z.object({ lhmm: num.nullable(), tplhmm: num.nullable(), ctplhmm: num.nullable() }),
        })
        .nullable()
        .optional(),
      swayCalibration: z
        .object({
          method: z.string(),
          subjects: z.array(z.string()),
          gains: z.object({ lhmm: z.array(num), tplhmm: z.array(num) }),
        })
        .optional(),
      notes: z.array(z.string()),
    }),
  });

/** Map-like objects of the bundle: their keys are data, always quoted in paths. */
const RECORDS = new Set(['generators', 'finalLogLik', 'angleConvention']);
/** JSON path text: generators["a:high"].tplhmm.chains[2].W[3][1] */
const formatPath = (path: readonly PropertyKey[]): string => issuePath(path, RECORDS);

function checkStructure(file: string, b: Bundle): void {
  const dim = b.features.names.length;
  const streams = STREAMS.length;
  const kinds = modelKinds();
  const hz = b.postureSplit?.lowPassHz;
  if (hz !== undefined && !(hz > 0 && hz < (b.fps ?? FPS) / 2))
    throw new FormatError(
      file,
      'postureSplit.lowPassHz',
      `a cutoff in (0, ${(b.fps ?? FPS) / 2}) Hz`,
      String(hz),
    );
  for (const key of GENERATOR_KEYS)
    if (!(key in b.generators))
      throw new FormatError(file, `generators[${JSON.stringify(key)}]`, 'a generator entry');
  for (const [key, g] of Object.entries(b.generators)) {
    const at = `generators[${JSON.stringify(key)}]`;
    if (g.fallback) {
      // Own keys only: "constructor" or "toString" would otherwise resolve to Object.prototype members.
      const target = Object.hasOwn(b.generators, g.fallback.to) ? b.generators[g.fallback.to] : undefined;
      if (!target || target.fallback)
        throw new FormatError(file, `${at}.fallback.to`, 'a trained generator', preview(g.fallback.to));
      continue;
    }
    const required = kinds.filter((k) => k.required);
    if (!g.posture || required.some((k) => kindParams(k, g) === null))
      throw new FormatError(
        file,
        `${at}`,
        `posture, ${required.map((k) => k.id).join(' and ')} models (or a fallback)`,
      );
    if (g.posture.length !== streams)
      throw new FormatError(file, `${at}.posture`, `${streams} values`, String(g.posture.length));
    if (g.sway)
      for (const kind of ['lhmm', 'tplhmm'] as const)
        checkStreamChains(file, `${at}.sway.${kind}`, g.sway[kind].chains, kind, streams, dim);
    for (const k of kinds) {
      const params = kindParams(k, g);
      if (params !== null && k.check)
        k.check(params, { file, at: `${at}.${k.id}`, featureDim: dim, streams });
    }
  }
}

/**
 * A carried bundle's state crosses phone boundaries, so every trained generator must have the same chains
 * per stream (topology; the emissions may be copies) in every model it has, and sway chains in all or none.
 */
function checkCarried(file: string, b: Bundle): void {
  const trained = Object.entries(b.generators).filter(([, g]) => !g.fallback);
  const withSway = trained.filter(([, g]) => g.sway).length;
  if (withSway !== 0 && withSway !== trained.length) {
    const [key] = trained.find(([, g]) => !g.sway)!;
    throw new FormatError(
      file,
      `generators[${JSON.stringify(key)}].sway`,
      'sway chains (the other generators have them)',
    );
  }
  const chainsOf = (g: GeneratorEntry): Record<string, readonly LoopChain[] | undefined> => ({
    ...Object.fromEntries(
      modelKinds().map((k) => {
        const params = kindParams(k, g);
        return [k.id, params !== null && k.chains ? k.chains(params) : undefined];
      }),
    ),
    'sway.lhmm': g.sway?.lhmm.chains,
    'sway.tplhmm': g.sway?.tplhmm.chains,
  });
  const [refKey, ref] = trained[0];
  const refChains = chainsOf(ref);
  for (const [key, g] of trained)
    for (const [kind, chains] of Object.entries(chainsOf(g))) {
      const base = kind.startsWith('sway') ? refChains[kind] : refChains[modelKinds()[0].id];
      if (!chains || !base) continue;
      for (let c = 0; c < chains.length; c++)
        if (JSON.stringify(chains[c].succ) !== JSON.stringify(base[c].succ))
          throw new FormatError(
            file,
            `generators[${JSON.stringify(key)}].${kind}.chains[${c}].succ`,
            `the topology of generators[${JSON.stringify(refKey)}] (a carried bundle shares each stream's chain)`,
            `${chains[c].nStates} states`,
          );
    }
}

/** How a bundle's recorded analysis settings compare with this code's. */
export function checkBundleAnalysis(b: Pick<Bundle, 'analysis'>, file = 'bundle'): AnalysisCheck {
  return checkAnalysisRecord(
    b.analysis,
    currentAnalysisRecord(),
    file,
    'analysis',
    'retrain it (npm run train)',
  );
}

export interface BundleLoadOptions {
  /**
   * Told when the bundle's analysis settings differ from this code's in a way it still runs with, or
   * when the bundle records none (then they are not checked). A difference that makes results wrong
   * (another frame rate or feature version) is a FormatError instead.
   */
  onWarning?: (message: string, check: AnalysisCheck) => void;
}

/**
 * Validates parsed JSON as a bundle; throws FormatError naming the path of the first problem, or the
 * analysis setting whose difference from this code's makes results wrong.
 */
export function validateBundle(json: unknown, file = 'bundle', options: BundleLoadOptions = {}): Bundle {
  if (json === null || typeof json !== 'object' || Array.isArray(json))
    throw new FormatError(file, '(root)', 'a JSON object', typeName(json));
  const obj = json as Record<string, unknown>;
  if (obj.format !== BUNDLE_FORMAT)
    throw new FormatError(file, 'format', JSON.stringify(BUNDLE_FORMAT), preview(obj.format));
  if (typeof obj.version !== 'number' || !Number.isInteger(obj.version))
    throw new FormatError(file, 'version', 'an integer', typeName(obj.version));
  if (obj.version > BUNDLE_VERSION)
    throw new FormatError(
      file,
      'version',
      `version <= ${BUNDLE_VERSION} (this build reads bundle version ${BUNDLE_VERSION}; the file is newer)`,
      String(obj.version),
    );
  const parsed = bundleSchema().safeParse(withSharedCoupling(obj, file));
  if (!parsed.success) {
    const issue = parsed.error.issues[0];
    const found = valueAt(json, issue.path);
    throw new FormatError(file, formatPath(issue.path), issueExpected(issue), foundText(found));
  }
  const b = { ...parsed.data, chainState: parsed.data.chainState ?? 'restart' } as Bundle;
  if (b.version === 1 && b.chainState !== 'restart')
    throw new FormatError(file, 'chainState', "absent in a version 1 bundle (or 'restart')", b.chainState);
  checkStructure(file, b);
  if (b.chainState === 'carried') checkCarried(file, b);
  const analysis = checkBundleAnalysis(b, file);
  const refused = analysis.differences.find((d) => d.refused);
  if (refused)
    throw new FormatError(
      file,
      `analysis.${refused.field}`,
      `${JSON.stringify(refused.current)} (this code's; the models would read features of another kind: retrain with npm run train)`,
      JSON.stringify(refused.recorded),
    );
  if (analysis.message !== null) options.onWarning?.(analysis.message, analysis);
  return b;
}

/** What a zod issue expected, in a FormatError's words. */
function issueExpected(issue: z.core.$ZodIssue): string {
  return 'expected' in issue && typeof issue.expected === 'string'
    ? issue.expected
    : issue.message.replace(/^Invalid input: /, '').replace(/^expected /, '');
}

const foundText = (v: unknown) => (v === undefined ? 'nothing' : typeName(v));

const sharedCouplingSchema = z.object({ U: z.array(z.array(z.array(z.array(num)))) });

/**
 * Version 3: `sharedCoupling.U` is the coupling of every generator whose `ctplhmm` has no `U` of its own
 * (a carried bundle's 23 generators share one, so it is stored once). Returns the JSON with each such
 * generator's `ctplhmm.U` set to it (new objects: the input is not changed) and `sharedCoupling` gone, so
 * the rest of the checks see every generator's coupling.
 */
function withSharedCoupling(obj: Record<string, unknown>, file: string): unknown {
  if (!('sharedCoupling' in obj)) return obj;
  if ((obj.version as number) < 3)
    throw new FormatError(file, 'sharedCoupling', 'absent in a version 1 or 2 bundle (or version 3)');
  const shared = sharedCouplingSchema.safeParse(obj.sharedCoupling);
  if (!shared.success) {
    const issue = shared.error.issues[0];
    const where = `sharedCoupling.${formatPath(issue.path)}`;
    throw new FormatError(
      file,
      where,
      issueExpected(issue),
      foundText(valueAt(obj.sharedCoupling, issue.path)),
    );
  }
  const { sharedCoupling: _, ...rest } = obj;
  const gens = obj.generators;
  if (gens === null || typeof gens !== 'object' || Array.isArray(gens)) return rest;
  const generators: Record<string, unknown> = {};
  for (const [key, g] of Object.entries(gens as Record<string, unknown>)) {
    const ct = g && typeof g === 'object' ? (g as Record<string, unknown>).ctplhmm : null;
    generators[key] =
      ct && typeof ct === 'object' && !Array.isArray(ct) && !('U' in ct)
        ? { ...(g as object), ctplhmm: { ...ct, U: shared.data.U } }
        : g;
  }
  return { ...rest, generators };
}

/** Parses bundle text (JSON errors are FormatErrors too). */
export function parseBundle(text: string, file = 'bundle', options: BundleLoadOptions = {}): Bundle {
  // UTF-16 length: at least the byte count of ASCII JSON, so a larger text is refused before parsing.
  if (text.length > MAX_BUNDLE_BYTES)
    throw new FormatError(
      file,
      '(file)',
      `at most ${MAX_BUNDLE_BYTES} bytes (the bundle size limit)`,
      `${text.length} characters`,
    );
  let json: unknown;
  try {
    json = JSON.parse(text);
  } catch (e) {
    throw new FormatError(file, 'JSON', 'valid JSON', (e as Error).message);
  }
  return validateBundle(json, file, options);
}

/** 6 significant digits; idempotent (round(round(x)) === round(x)). */
function roundNumber(v: number, digits = 6): number {
  if (!Number.isFinite(v) || Number.isInteger(v)) return v;
  return Number(v.toPrecision(digits));
}

/** Deep copy with every non-integer number rounded. */
export function roundBundle<T>(value: T, digits = 6): T {
  return JSON.parse(
    JSON.stringify(value, (_k, v) => (typeof v === 'number' ? roundNumber(v, digits) : v)),
  ) as T;
}

/**
 * The bundle as JSON text, numbers rounded (roundBundle). When at least two generators have a CTPLHMM and
 * all their couplings are equal (a carried bundle's shared U), the coupling is written once as version 3's
 * `sharedCoupling` and left out of the generators: a third of a carried bundle's size.
 */
export function serializeBundle(b: Bundle): string {
  const r = roundBundle(b);
  const withCt = Object.values(r.generators).filter((g) => g.ctplhmm);
  if (withCt.length < 2) return JSON.stringify(r);
  const first = JSON.stringify(withCt[0].ctplhmm!.U);
  if (withCt.some((g) => JSON.stringify(g.ctplhmm!.U) !== first)) return JSON.stringify(r);
  const generators: Record<string, unknown> = {};
  for (const [key, g] of Object.entries(r.generators)) {
    if (!g.ctplhmm) generators[key] = g;
    else {
      const { U: _, ...ct } = g.ctplhmm;
      generators[key] = { ...g, ctplhmm: ct };
    }
  }
  const { generators: _g, provenance, ...head } = r;
  return JSON.stringify({
    ...head,
    version: 3,
    sharedCoupling: { U: withCt[0].ctplhmm!.U },
    generators,
    provenance,
  });
}

/** The fixed header fields of a bundle, with the analysis settings of this code (training uses them). */
export function bundleHeader(
  postureWindow = POSTURE_WINDOW,
  chainState: ChainState = 'restart',
): Pick<
  Bundle,
  | 'format'
  | 'version'
  | 'fps'
  | 'streams'
  | 'angleConvention'
  | 'phones'
  | 'postureWindow'
  | 'chainState'
  | 'analysis'
> {
  return {
    postureWindow,
    chainState,
    analysis: currentAnalysisRecord(),
    format: BUNDLE_FORMAT,
    version: BUNDLE_VERSION,
    fps: FPS,
    streams: [...STREAMS],
    angleConvention: { ...ANGLE_CONVENTION },
    phones: [...PHONES],
  };
}

/** How the bundle's training split posture from shake (posture.ts splitPosture). */
export function bundlePostureSplit(b: Bundle): PostureSplit {
  return { window: b.postureWindow, lowPassHz: b.postureSplit?.lowPassHz, fps: b.fps ?? FPS };
}

/** The generator whose models serve `key` (follows a fallback). */
export function resolveGenerator(b: Bundle, key: string): { key: string; entry: GeneratorEntry } {
  const g = b.generators[key];
  if (!g) throw new FormatError('bundle', `generators[${JSON.stringify(key)}]`, 'a generator entry');
  if (g.fallback) return { key: g.fallback.to, entry: b.generators[g.fallback.to] };
  return { key, entry: g };
}

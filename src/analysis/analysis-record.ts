/**
 * The analysis settings a trained model depends on, as recorded in the model file (the bundle's
 * `analysis`, the phone model sidecar's `analysis`) and checked on load against the running code.
 * A model trained on pitch and energy made with other settings sees features of another
 * distribution: with another frame rate or feature version its input means something else, so it
 * is refused (REFUSED_FIELDS); with another pitch range or Praat setting it still runs but was
 * trained on a differently analysed signal, so it is loaded with a warning that names what differs.
 */
import { z } from 'zod';
import { FPS } from '../core/streams.ts';
import { type AnalysisSettings, analysisSettings } from './features.ts';

/**
 * Version of what extractFeatures computes beyond the recorded numbers (the grid mapping, the
 * unvoiced policy, the intensity floor): raise it when such a change makes old models stale.
 */
export const FEATURE_VERSION = 1;

export type SettingValue = number | string | boolean;
/** A record: values, or groups of values one level deep (`pitch.pitchCeiling`). */
export type AnalysisRecord = { [field: string]: SettingValue | { [field: string]: SettingValue } };

const setting = z.union([z.number().finite(), z.string(), z.boolean()]);
/** The stored form of an AnalysisRecord. */
export const analysisRecordSchema = z.record(z.string(), z.union([setting, z.record(z.string(), setting)]));

/** Fields whose difference makes a model's results wrong: loading refuses it. */
export const REFUSED_FIELDS: ReadonlySet<string> = new Set(['featureVersion', 'fps', 'frames.version']);

/** The record of an analysis made with `settings` (analyseAudio's AudioAnalysis.settings). */
export function analysisRecordOf(settings: AnalysisSettings, fps: number): AnalysisRecord {
  const { timeStep: _p, ...pitch } = settings.pitch;
  const { timeStep: _i, ...intensity } = settings.intensity;
  return {
    featureVersion: FEATURE_VERSION,
    fps,
    pitch: { method: 'To Pitch (ac)', ...pitch },
    intensity: { method: 'To Intensity', ...intensity },
  };
}

/** The settings this code analyses with (extractFeatures' defaults, laugh-pitch-range.ts). */
export function currentAnalysisRecord(): AnalysisRecord {
  return analysisRecordOf(analysisSettings(), FPS);
}

export interface SettingDifference {
  /** Dotted field name inside the record, e.g. `pitch.pitchCeiling`. */
  field: string;
  /** undefined: the file does not record the field. */
  recorded: SettingValue | undefined;
  /** undefined: this code has no such setting. */
  current: SettingValue | undefined;
  refused: boolean;
}

export interface AnalysisCheck {
  /** 'unknown': the file records no settings (made before they were recorded), so nothing is checked. */
  status: 'matches' | 'unknown' | 'differs';
  differences: SettingDifference[];
  /** What to tell the user (null when the settings match). */
  message: string | null;
  /** Some difference makes results wrong (REFUSED_FIELDS). */
  refused: boolean;
}

const flatten = (r: AnalysisRecord): Map<string, SettingValue> => {
  const out = new Map<string, SettingValue>();
  for (const [k, v] of Object.entries(r))
    if (typeof v === 'object' && v !== null) for (const [j, w] of Object.entries(v)) out.set(`${k}.${j}`, w);
    else out.set(k, v);
  return out;
};

const show = (v: SettingValue | undefined): string => (v === undefined ? 'absent' : JSON.stringify(v));

/**
 * Compares the record stored in `file` with the running code's. `at` is where the record sits in
 * the file (named in the messages), `retrain` how to make a fresh model.
 */
export function checkAnalysisRecord(
  recorded: AnalysisRecord | undefined,
  current: AnalysisRecord,
  file: string,
  at: string,
  retrain: string,
): AnalysisCheck {
  if (recorded === undefined)
    return {
      status: 'unknown',
      differences: [],
      refused: false,
      message: `${file} records no analysis settings (no "${at}"): whether it was trained with this code's pitch range and frame rate is unknown, not checked`,
    };
  const a = flatten(recorded);
  const b = flatten(current);
  const differences: SettingDifference[] = [];
  for (const field of new Set([...b.keys(), ...a.keys()]))
    if (a.get(field) !== b.get(field))
      differences.push({
        field,
        recorded: a.get(field),
        current: b.get(field),
        refused: REFUSED_FIELDS.has(field),
      });
  if (differences.length === 0) return { status: 'matches', differences, refused: false, message: null };
  const refused = differences.some((d) => d.refused);
  const list = differences
    .map((d) => `${at}.${d.field} ${show(d.recorded)} in the file, ${show(d.current)} in this code`)
    .join('; ');
  const effect = refused
    ? 'its results would be wrong, so it is not used'
    : 'it still runs, but on features analysed differently from its training data';
  return {
    status: 'differs',
    differences,
    refused,
    message: `${file} was trained with other analysis settings than this code's (${list}): ${effect}; ${retrain}`,
  };
}

/** The loaders' default: a difference is printed as a warning, a missing record passes quietly. */
export function warnIfStale(message: string, check: AnalysisCheck): void {
  if (check.status === 'differs') console.warn(`warning: ${message}`);
}

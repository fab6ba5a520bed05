/**
 * Node-only: the models shipped with the package (models/ next to src/ and dist/, so the same
 * relative URL works from the sources and from the npm package), read from disk, no network.
 */
import { readFile } from 'node:fs/promises';
import { fileURLToPath } from 'node:url';
import { warnIfStale } from './analysis/analysis-record.ts';
import { type Bundle, type BundleLoadOptions, parseBundle } from './models/bundle.ts';
import { type PlannerModel, parsePlannerModel } from './planner/planner-model.ts';
import type { OrtModule } from './transcription/classifier.ts';
import { loadPhoneModelFile } from './transcription/node/load-model-file.ts';
import type { PhoneModel, PhoneModelLoadOptions } from './transcription/phone-model.ts';

/** Absolute paths of the shipped model files. */
export const DEFAULT_MODEL_FILES = {
  bundle: fileURLToPath(new URL('../models/default.json', import.meta.url)),
  phones: fileURLToPath(new URL('../models/phones.onnx', import.meta.url)),
  phonesSidecar: fileURLToPath(new URL('../models/phones.json', import.meta.url)),
  planner: fileURLToPath(new URL('../models/planner.json', import.meta.url)),
} as const;

/**
 * Reads and validates a bundle file (default: the shipped models/default.json). Analysis settings that
 * differ from this code's are printed as a warning unless `onWarning` is given.
 */
export async function loadBundleFile(
  file: string = DEFAULT_MODEL_FILES.bundle,
  options: BundleLoadOptions = {},
): Promise<Bundle> {
  return parseBundle(await readFile(file, 'utf8'), file, { onWarning: options.onWarning ?? warnIfStale });
}

/** The shipped model bundle (23 generators x LHMM, TPLHMM, CTPLHMM). */
export function loadDefaultBundle(): Promise<Bundle> {
  return loadBundleFile(DEFAULT_MODEL_FILES.bundle);
}

/**
 * The shipped pseudo-phoneme recognizer (models/phones.onnx + phones.json). Release it with
 * `model.classifier.release()` when done.
 */
export function loadDefaultPhoneModel(
  options: { ort?: OrtModule } & PhoneModelLoadOptions = {},
): Promise<PhoneModel> {
  return loadPhoneModelFile(DEFAULT_MODEL_FILES.phones, options);
}

/** Reads and validates a laugh planner (default: the shipped models/planner.json). */
export async function loadPlannerFile(file: string = DEFAULT_MODEL_FILES.planner): Promise<PlannerModel> {
  return parsePlannerModel(await readFile(file, 'utf8'), file);
}

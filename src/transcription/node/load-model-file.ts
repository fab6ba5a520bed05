/**
 * Node-only: loads models/phones.onnx and its sidecar models/phones.json from disk. (The page
 * fetches the two files and calls loadPhoneModel itself.)
 */
import { readFile } from 'node:fs/promises';
import { fileURLToPath } from 'node:url';
import { FormatError } from '../../core/errors.ts';
import type { OrtModule } from '../classifier.ts';
import { warnIfStale } from '../../analysis/analysis-record.ts';
import { loadPhoneModel, type PhoneModel, type PhoneModelLoadOptions } from '../phone-model.ts';

/** The sidecar of `x.onnx` is `x.json`. */
export const sidecarPathOf = (onnxPath: string): string => onnxPath.replace(/\.onnx$/i, '') + '.json';

// Next to the package's sources and dist/ alike, so it does not depend on the working directory.
export const DEFAULT_MODEL_PATH = fileURLToPath(new URL('../../../models/phones.onnx', import.meta.url));

export async function loadPhoneModelFile(
  onnxPath = DEFAULT_MODEL_PATH,
  options: { ort?: OrtModule } & PhoneModelLoadOptions = {},
): Promise<PhoneModel> {
  const jsonPath = sidecarPathOf(onnxPath);
  let bytes: Uint8Array;
  let json: string;
  try {
    bytes = new Uint8Array(await readFile(onnxPath));
  } catch (e) {
    throw new FormatError(onnxPath, 'file', 'a readable ONNX model file', (e as Error).message);
  }
  try {
    json = await readFile(jsonPath, 'utf8');
  } catch (e) {
    throw new FormatError(
      jsonPath,
      'file',
      'a readable JSON sidecar next to the ONNX model',
      (e as Error).message,
    );
  }
  return loadPhoneModel(bytes, json, {
    ort: options.ort,
    onnxName: onnxPath,
    sidecarName: jsonPath,
    onWarning: options.onWarning ?? warnIfStale,
  });
}

/**
 * Recorded analysis settings: a model file says what pitch range, frame rate and feature version its
 * features were made with, and loading compares them with this code's.
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import {
  analysisRecordOf,
  checkAnalysisRecord,
  currentAnalysisRecord,
} from '../../src/analysis/analysis-record.ts';
import { analyseAudio } from '../../src/analysis/features.ts';
import { LAUGH_PITCH_CEILING } from '../../src/analysis/laugh-pitch-range.ts';
import { analysisJson } from '../../src/cli/analyze.ts';
import { FormatError } from '../../src/core/errors.ts';
import { bundleHeader, validateBundle } from '../../src/models/bundle.ts';
import { phoneAnalysisRecord } from '../../src/transcription/frame-features.ts';
import { parseSidecar } from '../../src/transcription/phone-model.ts';

const root = path.resolve(import.meta.dirname, '../..');
const goldenBundle = (): Record<string, unknown> =>
  JSON.parse(readFileSync(path.join(root, 'tests/fixtures/golden/bundle.json'), 'utf8'));
const shippedSidecar = (): Record<string, unknown> =>
  JSON.parse(readFileSync(path.join(root, 'models/phones.json'), 'utf8'));

/** Loads with every warning collected. */
function load<T>(fn: (onWarning: (m: string) => void) => T): { value: T; warnings: string[] } {
  const warnings: string[] = [];
  return { value: fn((m) => warnings.push(m)), warnings };
}

/** The FormatError `fn` throws (a test failure when it throws none or another error). */
function formatErrorOf(fn: () => unknown): FormatError {
  const e = (() => {
    try {
      fn();
    } catch (err) {
      return err;
    }
    return null;
  })();
  expect(e).toBeInstanceOf(FormatError);
  return e as FormatError;
}

const withCeiling = (record: ReturnType<typeof currentAnalysisRecord>, hz: number) => ({
  ...record,
  pitch: { ...(record.pitch as object), pitchCeiling: hz },
});

describe('recorded analysis settings', () => {
  it('the record holds the pitch range, frame rate and feature version the analysis uses', () => {
    const r = currentAnalysisRecord();
    expect(r.fps).toBe(125);
    expect(r.featureVersion).toBe(1);
    expect(r.pitch).toMatchObject({ pitchFloor: 75, pitchCeiling: LAUGH_PITCH_CEILING });
    expect(r.intensity).toMatchObject({ minPitch: 100, subtractMean: true });
    expect(checkAnalysisRecord(r, currentAnalysisRecord(), 'm.json', 'analysis', 'retrain')).toEqual({
      status: 'matches',
      differences: [],
      refused: false,
      message: null,
    });
  });

  it('new bundles carry the record of this code', () => {
    expect(bundleHeader().analysis).toEqual(currentAnalysisRecord());
  });

  it('a bundle with matching settings loads silently', () => {
    const json = { ...goldenBundle(), analysis: currentAnalysisRecord() };
    const { value, warnings } = load((onWarning) => validateBundle(json, 'b.json', { onWarning }));
    expect(warnings).toEqual([]);
    expect(value.analysis).toEqual(currentAnalysisRecord());
  });

  it('a bundle trained with another pitch ceiling is loaded with a warning naming the field, both values and the file', () => {
    const json = { ...goldenBundle(), analysis: withCeiling(currentAnalysisRecord(), 600) };
    const { warnings } = load((onWarning) => validateBundle(json, 'models/old.json', { onWarning }));
    expect(warnings).toHaveLength(1);
    expect(warnings[0]).toMatch(/^models\/old\.json /);
    expect(warnings[0]).toContain(
      `analysis.pitch.pitchCeiling 600 in the file, ${LAUGH_PITCH_CEILING} in this code`,
    );
    expect(warnings[0]).toContain('npm run train');
  });

  it('a bundle made at another frame rate or feature version is refused, naming the field and both values', () => {
    const fps = formatErrorOf(() =>
      validateBundle({ ...goldenBundle(), analysis: { ...currentAnalysisRecord(), fps: 100 } }, 'b.json'),
    );
    expect(fps.message).toMatch(/^b\.json: analysis\.fps: expected 125 \(this code's;.*found 100$/);
    const version = formatErrorOf(() =>
      validateBundle(
        { ...goldenBundle(), analysis: { ...currentAnalysisRecord(), featureVersion: 0 } },
        'b.json',
      ),
    );
    expect(version.where).toBe('analysis.featureVersion');
  });

  it('a bundle without a record is "unknown, not checked", said once as a note', () => {
    const json = goldenBundle();
    expect(json.analysis).toBeUndefined();
    const notes: { m: string; status: string }[] = [];
    validateBundle(json, 'b.json', { onWarning: (m, c) => notes.push({ m, status: c.status }) });
    expect(notes).toEqual([
      { m: expect.stringMatching(/^b\.json records no analysis settings.*not checked$/), status: 'unknown' },
    ]);
  });

  it('a phone model with matching settings loads silently; another pitch ceiling is a warning; another frame layout is refused', () => {
    const ok = load((onWarning) =>
      parseSidecar({ ...shippedSidecar(), analysis: phoneAnalysisRecord() }, 'phones.json', { onWarning }),
    );
    expect(ok.warnings).toEqual([]);
    const stale = load((onWarning) =>
      parseSidecar({ ...shippedSidecar(), analysis: withCeiling(phoneAnalysisRecord(), 600) }, 'p.json', {
        onWarning,
      }),
    );
    expect(stale.warnings).toHaveLength(1);
    expect(stale.warnings[0]).toMatch(
      /^p\.json .*analysis\.pitch\.pitchCeiling 600 in the file, 1000 in this code/,
    );
    expect(stale.warnings[0]).toContain('npm run train:phones');
    const frames = { ...(phoneAnalysisRecord().frames as object), nMel: 40 };
    const nMel = load((onWarning) =>
      parseSidecar({ ...shippedSidecar(), analysis: { ...phoneAnalysisRecord(), frames } }, 'p.json', {
        onWarning,
      }),
    );
    expect(nMel.warnings[0]).toContain('analysis.frames.nMel 40 in the file, 20 in this code');
    const version = { ...(phoneAnalysisRecord().frames as object), version: 2 };
    const e = formatErrorOf(() =>
      parseSidecar(
        { ...shippedSidecar(), analysis: { ...phoneAnalysisRecord(), frames: version } },
        'p.json',
      ),
    );
    expect(e.where).toBe('$.analysis.frames.version');
    expect(e.message).toContain('found 2');
  });

  it('analyze writes the settings the analysis really used', () => {
    const fs = 16000;
    const x = Float32Array.from({ length: fs / 2 }, (_, i) => 0.3 * Math.sin((2 * Math.PI * 220 * i) / fs));
    const audio = { sampleRate: fs, channels: [x] };
    const a = analyseAudio(audio, { pitchCeiling: 800 });
    const out = analysisJson('x.wav', a) as {
      analysis: Record<string, Record<string, unknown>>;
      praat: { settings: { pitch: { pitchCeiling: number } } };
    };
    expect(out.analysis.pitch.pitchCeiling).toBe(800);
    expect(out.praat.settings.pitch.pitchCeiling).toBe(800);
    expect(analysisRecordOf(a.settings, a.features.fps)).toEqual(out.analysis);
    const byDefault = analysisJson('x.wav', analyseAudio(audio)) as { analysis: object };
    expect(byDefault.analysis).toEqual(currentAnalysisRecord());
  });
});

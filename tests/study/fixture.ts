/** A small study on disk for the API tests: a valid manifest and placeholder stimulus files. */
import { mkdirSync, mkdtempSync, writeFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { getDesign } from '../../src/study/designs/index.ts';
import { type Design, type StudyManifest, validateManifest } from '../../src/study/manifest.ts';

/** A manifest of the design's conditions, questions and scale, with `samples` placeholder samples. */
export function makeManifest(design: Design, samples = 5, name = `t${design}`): StudyManifest {
  const d = getDesign(design);
  const conds = d.conditions.map((c) => c.id);
  return validateManifest({
    format: 'laughmotion-study',
    version: 1,
    name,
    design,
    createdAt: '2026-12-13T12:00:00.000Z',
    seed: 7,
    simulatedCorpus: true,
    dataNote: 'test fixture',
    source: {
      corpus: 'none',
      testSubject: 's3',
      bundle: 'none',
      bundleSha256: '0'.repeat(64),
      bundleTrainingSubjects: ['s1', 's2'],
    },
    conditions: conds.map((id) => ({ id, label: id.toUpperCase() })),
    questions: d.questions.map((q) => ({ ...q })),
    likert: d.scale ? { ...d.scale, labels: [...d.scale.labels] } : null,
    samples: Array.from({ length: samples }, (_, i) => ({
      id: `sample${i + 1}`,
      episode: { subject: 's3', id: `ep${i + 1}` },
      durationS: 9 + i,
      phones: 10,
      audio: `stimuli/sample${i + 1}.wav`,
      face: `stimuli/sample${i + 1}.face.json`,
      faceSeed: i,
      stimuli: conds.map((c, j) => ({
        id: `x${i}${j}${c}`,
        condition: c,
        motion: `stimuli/x${i}${j}.motion.csv`,
      })),
    })),
  });
}

export function makeStudyDir(design: Design, samples = 5): { dir: string; manifest: StudyManifest } {
  const dir = mkdtempSync(path.join(os.tmpdir(), 'laughmotion-study-'));
  const manifest = makeManifest(design, samples);
  mkdirSync(path.join(dir, 'stimuli'));
  for (const s of manifest.samples) {
    writeFileSync(path.join(dir, s.audio), 'RIFF');
    writeFileSync(path.join(dir, s.face), '{}');
    for (const st of s.stimuli) writeFileSync(path.join(dir, st.motion), 'time_s\n');
  }
  writeFileSync(path.join(dir, 'manifest.json'), JSON.stringify(manifest));
  return { dir, manifest };
}

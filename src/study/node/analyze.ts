/** `study analyze`: the stored answers -> tables, JSON, and the paper-style figure (SVG + PNG). */
import { mkdirSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { svgToPng, vegaLiteToSvg } from '../../report/node/plot.ts';
import {
  type AnswerRow,
  analysisText,
  analyzeStudy,
  demographicsSummary,
  type StudyAnalysis,
} from '../analysis.ts';
import { studyFigureSpec } from '../figure.ts';
import type { StudyManifest } from '../manifest.ts';
import type { StudyStore } from './storage.ts';

export interface AnalyzeOutput {
  analysis: StudyAnalysis;
  text: string;
  files: string[];
}

export function storeAnalysis(
  m: StudyManifest,
  store: StudyStore,
  options: { realOnly?: boolean; finishedOnly?: boolean } = {},
): StudyAnalysis {
  const people = store
    .participants()
    .filter((p) => (!options.realOnly || !p.simulated) && (!options.finishedOnly || p.finishedAt));
  const keep = new Set(people.map((p) => p.id));
  const all = store.exportRows().filter((r) => keep.has(r.participant));
  const trials = all.filter((r) => r.question === m.questions[0].id);
  const quality = {
    trials: trials.length,
    tooFast: trials.filter((r) => r.tooFast).length,
    meanPlays: trials.length ? trials.reduce((s, r) => s + r.plays, 0) / trials.length : Number.NaN,
  };
  const rows: AnswerRow[] = all.map((r) => ({
    participant: r.participant,
    sampleId: r.sampleId,
    question: r.question,
    condition: r.condition,
    value: r.value,
  }));
  return analyzeStudy(
    m,
    rows,
    {
      total: people.length,
      finished: people.filter((p) => p.finishedAt).length,
      simulated: people.filter((p) => p.simulated).length,
      demographics: demographicsSummary(people),
    },
    quality,
  );
}

export async function writeAnalysis(
  m: StudyManifest,
  a: StudyAnalysis,
  outDir: string,
): Promise<AnalyzeOutput> {
  mkdirSync(outDir, { recursive: true });
  const text = analysisText(a, m);
  const base = path.join(outDir, `study-${m.name}`);
  const svg = await vegaLiteToSvg(studyFigureSpec(a, m));
  writeFileSync(`${base}.svg`, svg);
  writeFileSync(`${base}.png`, svgToPng(svg, { width: 1100 }));
  writeFileSync(`${base}.txt`, `${text}\n`);
  writeFileSync(
    `${base}.json`,
    `${JSON.stringify({ manifest: { name: m.name, design: m.design, conditions: m.conditions, dataNote: m.dataNote, samples: m.samples }, analysis: a }, null, 2)}\n`,
  );
  return { analysis: a, text, files: [`${base}.txt`, `${base}.json`, `${base}.svg`, `${base}.png`] };
}

/**
 * The study's figure (Vega-Lite, DOM-free; the CLI renders it with src/report/node/plot.ts): the design's
 * own chart (designs/*.ts) under a title that names the study, its data and, when any participant was
 * simulated, says so.
 */
import type { TopLevelSpec } from 'vega-lite';
import type { StudyAnalysis } from './analysis.ts';
import { designOf, type StudyManifest } from './manifest.ts';

const SIMULATED_CAVEAT =
  'Simulated answers follow values assumed by the design by construction: this checks the pipeline, not the models.';

function studyTitle(a: StudyAnalysis, dataNote: string): string[] {
  const who =
    a.participants.simulated > 0
      ? `SIMULATED participants (${a.participants.simulated} of ${a.participants.total}; dry run, not people)`
      : `${a.participants.total} participants`;
  const lines = [`Study "${a.study}" (${a.design}): ${who}`, dataNote];
  if (a.participants.simulated > 0) lines.push(SIMULATED_CAVEAT);
  return lines;
}

export function studyFigureSpec(a: StudyAnalysis, m: StudyManifest): TopLevelSpec {
  return {
    $schema: 'https://vega.github.io/schema/vega-lite/v6.json',
    title: { text: studyTitle(a, m.dataNote), anchor: 'start', fontSize: 12 },
    ...designOf(m).figure(a.results, m),
  } as TopLevelSpec;
}

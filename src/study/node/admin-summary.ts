/** The admin page's view of a study's progress (GET /api/admin/summary). */
import type { AdminSummary } from '../api-schemas.ts';
import { type StudyManifest, stimulusIndex } from '../manifest.ts';
import type { StudyStore } from './storage.ts';

/** Progress for the admin page: participants, answers per condition and per sample. */
export function adminSummary(m: StudyManifest, store: StudyStore): AdminSummary {
  const people = store.participants();
  const finished = new Set(people.filter((p) => p.finishedAt).map((p) => p.id));
  const rows = store.exportRows();
  const first = m.questions[0].id;
  const perCondition = new Map(m.conditions.map((c) => [c.id, { answers: 0, finishedAnswers: 0 }]));
  const trials = new Map(m.samples.map((s) => [s.id, 0]));
  const shown = new Map(m.samples.map((s) => [s.id, Object.fromEntries(m.conditions.map((c) => [c.id, 0]))]));
  const conditionOf = stimulusIndex(m);
  const perClip: Record<string, number> = {};
  let last: string | null = null;
  for (const r of rows) {
    const c = perCondition.get(r.condition);
    if (c) {
      c.answers++;
      if (finished.has(r.participant)) c.finishedAnswers++;
    }
    if (r.question !== first) continue;
    trials.set(r.sampleId, (trials.get(r.sampleId) ?? 0) + 1);
    if (last === null || r.answeredAt > last) last = r.answeredAt;
    if (!finished.has(r.participant)) continue;
    const counts = shown.get(r.sampleId);
    for (const id of r.shown.split(' ')) {
      const c = conditionOf.get(id)?.condition;
      if (counts && c !== undefined) counts[c]++;
    }
    perClip[r.stimulusId] = (perClip[r.stimulusId] ?? 0) + 1;
  }
  const c = store.counts();
  return {
    study: m.name,
    design: m.design,
    participants: c.participants,
    finished: c.finished,
    simulated: people.filter((p) => p.simulated).length,
    responses: c.responses,
    answers: c.answers,
    conditions: m.conditions.map((x) => ({ id: x.id, label: x.label, ...perCondition.get(x.id)! })),
    samples: m.samples.map((s) => ({
      id: s.id,
      episode: `${s.episode.subject}/${s.episode.id}`,
      trials: trials.get(s.id) ?? 0,
      shown: shown.get(s.id) ?? {},
    })),
    ...(m.likert ? { ratingsPerClip: perClip } : {}),
    lastAnswerAt: last,
  };
}

/**
 * The study fault campaign (tests/study/load/faults.ts): every fault kind, three seeds, 150
 * participants at concurrency 25 each (`--quick`: one seed, 40 participants). Figures per kind: the
 * acknowledged answers that were lost, stored twice or stored behind a 5xx (all must be 0), with the
 * run's counts in the note. Kinds that need root are reported as skipped without it.
 */
import { FAULT_KINDS, faultRun, faultSupport, reportLine } from '../study/load/faults.ts';
import type { Bench, BenchFigure } from './bench-api.ts';

const bench: Bench = async ({ quick }) => {
  const seeds = quick ? ['q1'] : ['f1', 'f2', 'f3'];
  const participants = quick ? 40 : 150;
  const figures: BenchFigure[] = [];
  for (const kind of FAULT_KINDS) {
    const can = faultSupport()[kind];
    if (can !== true) {
      console.log(`  ${kind}: skipped (${can})`);
      continue;
    }
    let bad = 0;
    let acked = 0;
    let refusals = 0;
    let notOpened = 0;
    for (const seed of seeds) {
      const r = await faultRun(kind, { participants, seed });
      console.log(`  ${reportLine(r)}`);
      bad += r.check.lost + r.check.duplicates + r.check.untruthful5xx + r.load.unexpected.length;
      if (r.check.opened !== true) notOpened++;
      acked += r.check.ackedAnswers;
      refusals += r.refusals;
    }
    figures.push({
      id: `study.faults.${quick ? 'quick.' : ''}${kind}.violations`,
      label: `${kind}: answers lost, duplicated or stored behind a 5xx, and runs whose study did not open (${seeds.length} run(s))`,
      value: bad + notOpened,
      unit: 'count',
      better: 'lower',
      note: `${acked} answers acknowledged over ${seeds.length} run(s) of ${participants} participants; ${refusals} truthful 5xx`,
    });
  }
  return figures;
};

export default bench;

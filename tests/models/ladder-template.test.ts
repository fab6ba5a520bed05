import { spawnSync } from 'node:child_process';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import { ladderTemplate, sineTemplate, templateByName } from '../../src/models/emission-templates.ts';
import { compileTopology, samplePath } from '../../src/models/forward-backward.ts';
import { type SwitchingSequence, trainSwitchingLhmm } from '../../src/models/switching-chains.ts';

/**
 * Posture-band episodes: at rest (0) for a while, then a lean of 6 deg built up over 0.4 s, held for 1-2 s,
 * and back the same way, twice per episode, plus noise.
 */
function leans(seed: number, nSeq: number, T: number): SwitchingSequence[] {
  const rng = new Rng(seed);
  return Array.from({ length: nSeq }, () => {
    const y = new Float64Array(T);
    for (const start of [100 + rng.int(100), 600 + rng.int(100)]) {
      const hold = 125 + rng.int(125);
      for (let t = 0; t < T; t++) {
        const up = Math.min(1, Math.max(0, (t - start) / 50));
        const down = Math.min(1, Math.max(0, (t - start - 50 - hold) / 50));
        y[t] += 6 * (up - down);
      }
    }
    for (let t = 0; t < T; t++) y[t] += rng.normal(0, 0.2);
    const phi = new Float64Array(T * 2);
    for (let t = 0; t < T; t++) phi[2 * t] = 1;
    return { y, group: new Int32Array(T), phi };
  });
}

describe('ladder template', () => {
  const ladder = ladderTemplate(7);

  it('is 7 levels, each one up and one down from its neighbours, with no loop bounds', () => {
    expect(templateByName('ladder7')).toEqual(ladder);
    expect(ladder.assign).toEqual([0, 1, 2, 3, 4, 5, 6]);
    expect(ladder.succ![0]).toEqual([0, 1]);
    expect(ladder.succ![3]).toEqual([3, 4, 2]);
    expect(ladder.succ![6]).toEqual([6, 5]);
    expect(ladder.bounds).toEqual({ maxBack: 1, minNext: 0 });
    expect(() => ladderTemplate(1)).toThrow(RangeError);
  });

  it('learns leans that come back the way they went: a sample holds a level and moves both ways', () => {
    const seqs = leans(5, 6, 1250);
    const fit = trainSwitchingLhmm(ladder, seqs, 1, { maxIter: 40 });
    const loop = trainSwitchingLhmm(sineTemplate(8, 7), seqs, 1, { maxIter: 40 });
    expect(fit.logLik).toBeGreaterThan(loop.logLik);
    // Down moves are not held under the loop's 0.05 bound: some level steps down with more.
    const topo = compileTopology(fit.chain.succ);
    const rows = fit.rows[0];
    const down = Array.from({ length: 5 }, (_, i) => rows[topo.rowStart[i + 1] + 2]);
    expect(Math.max(...down)).toBeGreaterThan(0.05);
    // A sample: ups and downs about equally often, and long holds at the lean's level.
    const path = samplePath(topo, fit.chain.pi, 50000, rows, 0, new Rng(2));
    let ups = 0;
    let downs = 0;
    let longest = 0;
    let run = 0;
    for (let t = 1; t < path.length; t++) {
      if (path[t] > path[t - 1]) ups++;
      if (path[t] < path[t - 1]) downs++;
      run = path[t] === path[t - 1] ? run + 1 : 0;
      longest = Math.max(longest, run);
    }
    expect(ups).toBeGreaterThan(50);
    expect(Math.abs(ups - downs)).toBeLessThanOrEqual(7);
    expect(longest).toBeGreaterThan(100);
  });
});

it('npm run train --sway-templates refuses an unknown template, naming the ladders, before reading anything', () => {
  const root = path.resolve(import.meta.dirname, '../..');
  const args = ['--corpus', 'no-such-dir', '--train-subjects', 's1', '--out', 'x.json'];
  const r = spawnSync(
    process.execPath,
    ['--import', 'tsx', path.join(root, 'src/cli/train.ts'), ...args, '--sway-templates', 'ladder1'],
    { cwd: root, encoding: 'utf8', timeout: 60_000 },
  );
  expect(r.status).toBe(2);
  expect(r.stderr).toContain('--sway-templates: unknown template "ladder1"');
  expect(r.stderr).toContain('ladder9');
});

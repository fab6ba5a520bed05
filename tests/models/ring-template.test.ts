import { spawnSync } from 'node:child_process';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { Rng } from '../../src/core/prng.ts';
import { sineTemplate, templateByName, twoRingTemplate } from '../../src/models/emission-templates.ts';
import { compileTopology, samplePath } from '../../src/models/forward-backward.ts';
import { type SwitchingSequence, trainSwitchingLhmm } from '../../src/models/switching-chains.ts';

/** A 5 Hz shake whose size alternates between 2 and 0.6 every second (125 fps), plus sensor noise. */
function changingShake(seed: number, nSeq: number, T: number): SwitchingSequence[] {
  const rng = new Rng(seed);
  return Array.from({ length: nSeq }, () => {
    const phase = rng.next() * 2 * Math.PI;
    const y = Float64Array.from({ length: T }, (_, t) => {
      const size = Math.floor(t / 125) % 2 === 0 ? 2 : 0.6;
      return size * Math.sin((2 * Math.PI * 5 * t) / 125 + phase) + rng.normal(0, 0.1);
    });
    const phi = new Float64Array(T * 2);
    for (let t = 0; t < T; t++) phi[2 * t] = 1;
    return { y, group: new Int32Array(T), phi };
  });
}

describe('two-ring loop template', () => {
  const ring = twoRingTemplate(8, 9);

  it('templates are also built from their name patterns', () => {
    expect(templateByName('sine16x9')).toEqual(sineTemplate(16, 9));
    expect(templateByName('sine12x9a0.5')).toEqual(sineTemplate(12, 9, 0.5));
    expect(templateByName('ring10x7')).toEqual(twoRingTemplate(10, 7));
    expect(templateByName('ladder5')?.nStates).toBe(5);
    for (const bad of ['sine2x5', 'sine8x1', 'ring2x9', 'ladder1', 'sine8x5a2', 'loop8'])
      expect(templateByName(bad)).toBeUndefined();
  });

  it('is a full and a half-amplitude loop joined at their first states', () => {
    expect(ring.name).toBe('ring8x9');
    expect(templateByName('ring8x9')).toEqual(ring);
    expect(ring.nStates).toBe(16);
    const centre = 4;
    const swing = (a: number[]) => Math.max(...a.map((k) => Math.abs(k - centre)));
    expect(swing(ring.assign.slice(0, 8))).toBe(4);
    expect(swing(ring.assign.slice(8))).toBe(2);
    expect(ring.succ![0]).toEqual([0, 1, 9]);
    expect(ring.succ![8]).toEqual([8, 9, 1]);
    for (let k = 1; k < 8; k++) {
      expect(ring.succ![k]).toEqual([k, (k + 1) % 8, k - 1]);
      expect(ring.succ![8 + k]).toEqual([8 + k, 8 + ((k + 1) % 8), 8 + k - 1]);
    }
  });

  it('learns both sizes of a shake that changes size, and a sample from it shakes in both loops', () => {
    const seqs = changingShake(3, 6, 750);
    const fit = trainSwitchingLhmm(ring, seqs, 1, { maxIter: 40 });
    const one = trainSwitchingLhmm(sineTemplate(8, 9), seqs, 1, { maxIter: 40 });
    expect(fit.logLik).toBeGreaterThan(one.logLik);
    // Sample the trained chain and count the frames spent in each loop.
    const T = 20000;
    const path = samplePath(compileTopology(fit.chain.succ), fit.chain.pi, T, fit.rows[0], 0, new Rng(9));
    let inSmall = 0;
    let moves = 0;
    for (let t = 0; t < T; t++) {
      if (t > 0 && path[t] !== path[t - 1]) moves++;
      if (path[t] >= 8) inSmall++;
    }
    expect(inSmall / T).toBeGreaterThan(0.15);
    expect(inSmall / T).toBeLessThan(0.85);
    // It loops near the shake's rate (5 Hz x 8 states = 40 moves per second), not parked.
    expect(moves / (T / 125)).toBeGreaterThan(20);
  });
});

describe('npm run train --shake-templates', () => {
  it('refuses an unknown template, naming the known ones, before reading anything', () => {
    const root = path.resolve(import.meta.dirname, '../..');
    const r = spawnSync(
      process.execPath,
      [
        '--import',
        'tsx',
        path.join(root, 'src/cli/train.ts'),
        '--corpus',
        'no-such-dir',
        '--train-subjects',
        's1',
        '--out',
        'x.json',
        '--shake-templates',
        'sine8x5,ring2x9',
      ],
      { cwd: root, encoding: 'utf8', timeout: 60_000 },
    );
    expect(r.status).toBe(2);
    expect(r.stderr).toContain('unknown template "ring2x9"');
    expect(r.stderr).toContain('ring8x9');
    expect(r.stderr).toContain('ring{n}x{M}');
  });
});

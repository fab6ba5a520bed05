/**
 * The study server under real faults, a seeded slice (the full campaign: `npm run bench -- study-faults`):
 * `study:serve` in a child process under load while it is SIGKILLed, its journal is left torn, its disk
 * fills, its folder turns read-only or its database file immutable. Every run must end with 0
 * acknowledged answers lost, 0 duplicates, no 5xx whose answer was stored, and the study opening.
 * The disk, folder and file faults need root (mount, chattr) and are skipped without it.
 */
import { describe, expect, it } from 'vitest';
import { FAULT_KINDS, faultRun, faultSupport, reportLine } from './load/faults.ts';

const support = faultSupport();

describe('study server under faults (seeded slice)', () => {
  for (const kind of FAULT_KINDS) {
    const can = support[kind];
    it.skipIf(can !== true)(
      `${kind}${can === true ? '' : ` (skipped: ${can})`}`,
      { timeout: 120_000 },
      async () => {
        const r = await faultRun(kind, {
          participants: 12,
          concurrency: 6,
          seed: 'ci',
          crashes: kind === 'sigkill' ? 2 : 1,
        });
        const line = reportLine(r);
        expect(r.check.opened, line).toBe(true);
        expect([r.check.lost, r.check.duplicates, r.check.untruthful5xx], line).toEqual([0, 0, 0]);
        expect(r.load.unexpected, line).toEqual([]);
        expect(r.check.ackedAnswers, line).toBeGreaterThan(0);
        if (kind === 'sigkill') expect(r.kills).toBe(2);
        if (kind === 'partial-line') expect(r.storageLog.join('\n')).toContain('a torn last line');
        // The fault was met (refusals), and lifted (answers acknowledged after it).
        if (kind === 'disk-full' || kind === 'read-only') {
          expect(r.refusals, line).toBeGreaterThan(0);
          expect(r.storageLog.join('\n')).toMatch(/not saved: (ENOSPC|EROFS)/);
        }
        if (kind === 'immutable-db') {
          expect(r.refusals, line).toBe(0);
          expect(r.storageLog.join('\n')).toMatch(/responses\.sqlite: not (updated|written at open)/);
        }
      },
    );
  }
});

/**
 * A seeded slice of every fuzz target (the full campaign is `npm run fuzz`): damaged inputs are read
 * or fail with a FormatError, none takes over a second or holds over 64 MB.
 */
import { describe, expect, it } from 'vitest';
import { type CampaignResult, runCampaign } from './campaign.ts';
import { makeTargets, TARGET_NAMES } from './targets.ts';

const SLICE: Record<(typeof TARGET_NAMES)[number], number> = {
  bvh: 100,
  csv: 150,
  textgrid: 150,
  wav: 150,
  manifest: 100,
  phones: 60,
  bundle: 15,
  'study-api': 150,
};

const targets = makeTargets();

function summary(r: CampaignResult): string {
  return r.findings.map((f) => `#${f.index} ${f.kind}: ${f.detail} ${f.head}`).join('\n');
}

describe('fuzz slice', () => {
  for (const name of TARGET_NAMES) {
    it(`${name}: ${SLICE[name]} damaged inputs, only FormatErrors, none slow or ballooning`, async () => {
      const r = await runCampaign(targets[name], { n: SLICE[name], seed: 'ci' });
      expect(r.crashes + r.slow + r.allocOutliers, summary(r)).toBe(0);
      expect(r.formatErrors).toBeGreaterThan(SLICE[name] / 3); // the damage does break inputs
    });
  }
});

/**
 * laugh() in the page, for the Node/browser identity test and the in-page bench:
 * window.plannedLaugh.digests(bundleUrl, plannerUrl, configs) -> the bit digests of each config's parts
 * (laugh-digests.ts); window.plannedLaugh.time(bundleUrl, plannerUrl, options) -> per-run milliseconds;
 * window.plannedLaugh.mathDigests(n) -> the portable functions' digests on tests/core/portable-math-grid.ts.
 */
import { parseBundle } from '../../../src/models/bundle.ts';
import { portableMathDigests } from '../../core/portable-math-grid.ts';
import { parsePlannerModel } from '../../../src/planner/planner-model.ts';
import { laughDigests, type LaughConfig, timeLaughs, type TimingOptions } from '../laugh-digests.ts';

const load = async (url: string) => (await fetch(url)).text();

async function models(bundleUrl: string, plannerUrl: string) {
  return {
    bundle: parseBundle(await load(bundleUrl), bundleUrl),
    planner: parsePlannerModel(await load(plannerUrl), plannerUrl),
  };
}

const api = {
  mathDigests: (n: number) => portableMathDigests(n),
  async digests(bundleUrl: string, plannerUrl: string, configs: LaughConfig[]) {
    const { bundle, planner } = await models(bundleUrl, plannerUrl);
    return configs.map((c) => laughDigests(bundle, planner, c));
  },
  async time(bundleUrl: string, plannerUrl: string, options: TimingOptions) {
    const { bundle, planner } = await models(bundleUrl, plannerUrl);
    return timeLaughs(bundle, planner, options);
  },
};

(window as unknown as { plannedLaugh: typeof api }).plannedLaugh = api;
document.title = 'ready';

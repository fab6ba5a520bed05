/**
 * The fuzz campaign: `npm run fuzz -- --target bvh|csv|textgrid|wav|bundle|manifest|phones|study-api|all
 * [--n 100000] [--seed S]`. Inputs run in a worker thread with a 1 MB stack (as the main thread has)
 * in slices; an input still running after --hang-s seconds, or one that exhausts the worker's heap, is
 * counted and skipped, and the slice restarts. Prints, per target, the exceptions other than
 * FormatError, the inputs over 1 s and the inputs allocating over 64 MB, with the first findings.
 * Exit status 1 when any of the three is non-zero.
 */
import { Worker } from 'node:worker_threads';
import { ALLOC_LIMIT, type CampaignResult, type Finding, SLOW_MS } from './campaign.ts';
import { makeTargets, TARGET_NAMES } from './targets.ts';

function arg(name: string): string | undefined {
  const i = process.argv.indexOf(`--${name}`);
  return i >= 0 ? process.argv[i + 1] : undefined;
}
const targetArg = arg('target') ?? 'all';
const seed = arg('seed') ?? 'fuzz';
const hangMs = Number(arg('hang-s') ?? 20) * 1000;
const slice = Number(arg('slice') ?? 2000);
const names = targetArg === 'all' ? [...TARGET_NAMES] : targetArg.split(',');
const targets = makeTargets();
for (const n of names)
  if (!(n in targets)) throw new Error(`unknown target ${n} (${TARGET_NAMES.join(', ')})`);

const api = import.meta.resolve('tsx/esm/api');
const workerUrl = new URL('./worker.ts', import.meta.url).href;
const boot = new URL(
  `data:text/javascript,${encodeURIComponent(`const { register } = await import(${JSON.stringify(api)}); register(); await import(${JSON.stringify(workerUrl)});`)}`,
);

/** Runs inputs [from, to) skipping `skip`; resolves with the result, or with the index that hung or died. */
function runSlice(
  target: string,
  from: number,
  to: number,
  skip: number[],
): Promise<{ result: CampaignResult } | { failed: number; why: string }> {
  const progress = new SharedArrayBuffer(4);
  const cell = new Int32Array(progress);
  Atomics.store(cell, 0, from);
  return new Promise((resolve) => {
    const w = new Worker(boot, {
      workerData: { target, from, to, seed, skip, progress },
      resourceLimits: { stackSizeMb: 1, maxOldGenerationSizeMb: 1536 },
    });
    let last = -1;
    let since = Date.now();
    let done = false;
    const finish = (v: { result: CampaignResult } | { failed: number; why: string }) => {
      if (done) return;
      done = true;
      clearInterval(timer);
      resolve(v);
    };
    const timer = setInterval(() => {
      const i = Atomics.load(cell, 0);
      if (i !== last) {
        last = i;
        since = Date.now();
      } else if (Date.now() - since > hangMs) {
        void w.terminate();
        finish({ failed: i, why: `hang: still running after ${hangMs / 1000} s` });
      }
    }, 200);
    w.on('message', (result: CampaignResult) => finish({ result }));
    w.on('error', (e: Error) =>
      finish({ failed: Atomics.load(cell, 0), why: `worker died: ${e.message.slice(0, 200)}` }),
    );
    w.on('exit', () => finish({ failed: Atomics.load(cell, 0), why: 'worker exited' }));
  });
}

function merge(into: CampaignResult, r: CampaignResult): void {
  for (const k of [
    'inputs',
    'formatErrors',
    'accepted',
    'crashes',
    'slow',
    'allocOutliers',
    'harnessErrors',
  ] as const)
    into[k] += r[k];
  into.maxMs = Math.max(into.maxMs, r.maxMs);
  into.maxWallMs = Math.max(into.maxWallMs, r.maxWallMs);
  into.maxAllocMb = Math.max(into.maxAllocMb, r.maxAllocMb);
  into.maxInputBytes = Math.max(into.maxInputBytes, r.maxInputBytes);
  into.findings.push(...r.findings.slice(0, Math.max(0, 20 - into.findings.length)));
}

async function campaign(name: string): Promise<CampaignResult & { hangs: number }> {
  const n = Number(arg('n') ?? targets[name].fullN);
  const total = { ...(await emptyResult(name)), hangs: 0 };
  const t0 = Date.now();
  for (let from = 0; from < n; from += slice) {
    const to = Math.min(n, from + slice);
    const skip: number[] = [];
    for (;;) {
      const r = await runSlice(name, from, to, skip);
      if ('result' in r) {
        merge(total, r.result);
        break;
      }
      // The input that hung or killed the worker: counted, then the slice reruns without it.
      skip.push(r.failed);
      total.inputs++;
      const f: Finding = {
        index: r.failed,
        kind: r.why.startsWith('hang') ? 'slow' : 'crash',
        detail: r.why,
        inputBytes: -1,
        head: '',
      };
      if (f.kind === 'slow') {
        total.hangs++;
        total.slow++;
      } else total.crashes++;
      if (total.findings.length < 20) total.findings.push(f);
    }
    process.stderr.write(`\r${name}: ${to}/${n} inputs, ${((Date.now() - t0) / 1000).toFixed(0)} s`);
  }
  process.stderr.write('\n');
  return total;
}

async function emptyResult(name: string): Promise<CampaignResult> {
  return {
    target: name,
    inputs: 0,
    formatErrors: 0,
    accepted: 0,
    crashes: 0,
    slow: 0,
    allocOutliers: 0,
    harnessErrors: 0,
    maxMs: 0,
    maxWallMs: 0,
    maxAllocMb: 0,
    maxInputBytes: 0,
    findings: [],
  };
}

let bad = 0;
const rows: string[] = [];
for (const name of names) {
  const t0 = Date.now();
  const r = await campaign(name);
  bad += r.crashes + r.slow + r.allocOutliers;
  rows.push(
    `| ${name} | ${r.inputs} | ${r.formatErrors} | ${r.accepted} | ${r.crashes} | ${r.slow} (${r.hangs} hung) | ${r.allocOutliers} | ${r.harnessErrors} | ${r.maxMs.toFixed(0)} | ${r.maxWallMs.toFixed(0)} | ${r.maxAllocMb.toFixed(1)} | ${(r.maxInputBytes / 1024).toFixed(0)} | ${((Date.now() - t0) / 1000).toFixed(0)} |`,
  );
  for (const f of r.findings)
    console.log(`${name} #${f.index} ${f.kind}: ${f.detail} (${f.inputBytes} bytes) ${f.head}`);
}
console.log(
  `\nseed ${JSON.stringify(seed)}; slow = over ${SLOW_MS} ms of CPU time; alloc = over ${ALLOC_LIMIT / 2 ** 20} MB held for an input of <= 1 MB`,
);
console.log(
  '| target | inputs | FormatError | accepted | other exceptions | slow | alloc outliers | harness errors | max CPU ms | max wall ms | max MB | max input KB | wall s |',
);
console.log('|---|---|---|---|---|---|---|---|---|---|---|---|---|');
for (const row of rows) console.log(row);
process.exitCode = bad > 0 ? 1 : 0;

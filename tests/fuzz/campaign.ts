/**
 * One fuzz campaign in the current thread: input i is built from a generator seeded by (seed, target, i),
 * so any single input can be rebuilt from its index. Counts exceptions other than FormatError, inputs
 * over the time limit and inputs allocating more than the memory limit (heap + array buffers still held
 * after the call, with its result alive).
 */
import { FormatError } from '../../src/core/errors.ts';
import { Rng } from '../../src/core/prng.ts';
import type { FuzzInput, FuzzTarget } from './targets.ts';

export const SLOW_MS = 1000;
export const ALLOC_LIMIT = 64 * 1024 * 1024;

export interface Finding {
  index: number;
  kind: 'crash' | 'slow' | 'alloc' | 'harness';
  detail: string;
  inputBytes: number;
  /** The start of the input, for a first look (rebuild the whole one with inputAt). */
  head: string;
}

export interface CampaignResult {
  target: string;
  inputs: number;
  formatErrors: number;
  accepted: number;
  crashes: number;
  slow: number;
  allocOutliers: number;
  /** Inputs the mutators failed to build (not counted as inputs). */
  harnessErrors: number;
  /** Longest CPU time of one input (ms), and longest wall time. */
  maxMs: number;
  maxWallMs: number;
  maxAllocMb: number;
  maxInputBytes: number;
  findings: Finding[];
}

export function inputAt(target: FuzzTarget, seed: string, index: number): FuzzInput {
  return target.input(new Rng(`${seed}:${target.name}:${index}`));
}

const heldBytes = () => {
  const m = process.memoryUsage();
  return m.heapUsed + m.arrayBuffers;
};

function headOf(x: FuzzInput): string {
  const s =
    typeof x === 'string'
      ? x.slice(0, 160)
      : Array.from(x.subarray(0, 48), (b) => b.toString(16).padStart(2, '0')).join('');
  return JSON.stringify(s);
}

export async function runCampaign(
  target: FuzzTarget,
  options: {
    n: number;
    seed: string;
    from?: number;
    skip?: ReadonlySet<number>;
    onInput?: (index: number) => void;
    keepFindings?: number;
  },
): Promise<CampaignResult> {
  await target.prepare?.();
  const r: CampaignResult = {
    target: target.name,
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
  const keep = options.keepFindings ?? 20;
  const held: unknown[] = [null];
  const note = (f: Finding) => {
    if (r.findings.length < keep) r.findings.push(f);
  };
  for (let i = options.from ?? 0; i < options.n; i++) {
    if (options.skip?.has(i)) continue;
    options.onInput?.(i);
    let input: FuzzInput;
    try {
      input = inputAt(target, options.seed, i);
    } catch (e) {
      // A fault of the harness's mutators, not of the reader under test: counted apart.
      r.harnessErrors++;
      note({
        index: i,
        kind: 'harness',
        detail: String((e as Error)?.message).slice(0, 300),
        inputBytes: -1,
        head: '',
      });
      continue;
    }
    const size = input.length;
    r.maxInputBytes = Math.max(r.maxInputBytes, size);
    const before = heldBytes();
    const t0 = performance.now();
    const c0 = process.cpuUsage();
    try {
      // Held until memory is measured, so what the reader returns counts.
      const out = target.run(input);
      held[0] = out instanceof Promise ? await out : out;
      r.accepted++;
    } catch (e) {
      if (e instanceof FormatError) r.formatErrors++;
      else {
        r.crashes++;
        const err = e as Error;
        note({
          index: i,
          kind: 'crash',
          detail: `${err?.name}: ${String(err?.message).slice(0, 300)}`,
          inputBytes: size,
          head: headOf(input),
        });
      }
    }
    const wallMs = performance.now() - t0;
    const c = process.cpuUsage(c0);
    // CPU time, not wall time, decides "slow": the machine is shared, and a campaign's verdict must not
    // depend on what else runs. Wall time is reported as well.
    const ms = (c.user + c.system) / 1000;
    const alloc = heldBytes() - before;
    r.inputs++;
    r.maxMs = Math.max(r.maxMs, ms);
    r.maxWallMs = Math.max(r.maxWallMs, wallMs);
    r.maxAllocMb = Math.max(r.maxAllocMb, alloc / 2 ** 20);
    if (ms > SLOW_MS) {
      r.slow++;
      note({
        index: i,
        kind: 'slow',
        detail: `${ms.toFixed(0)} ms CPU, ${wallMs.toFixed(0)} ms wall`,
        inputBytes: size,
        head: headOf(input),
      });
    }
    if (size <= 2 ** 20 && alloc > ALLOC_LIMIT) {
      r.allocOutliers++;
      note({
        index: i,
        kind: 'alloc',
        detail: `${(alloc / 2 ** 20).toFixed(0)} MB held`,
        inputBytes: size,
        head: headOf(input),
      });
    }
    held[0] = null;
  }
  await target.dispose?.();
  return r;
}

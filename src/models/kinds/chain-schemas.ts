/**
 * The loop chains' JSON shapes (model-types.ts) as zod schemas, and the checks a schema cannot express
 * (array lengths agree with nStates / succ / featureDim, rows are distributions), shared by the kinds
 * and the bundle's sway chains.
 */
import { z } from 'zod';
import { FormatError } from '../../core/errors.ts';
import type { LhmmParams, TplhmmParams } from '../model-types.ts';

export const num = z.number().refine(Number.isFinite, 'expected finite number');
export const int = z.number().int();
const chainBase = {
  nStates: int.min(1),
  succ: z.array(z.array(int.min(0))),
  means: z.array(num),
  sds: z.array(num.refine((v) => v > 0, 'expected positive number')),
  pi: z.array(num.refine((v) => v >= 0, 'expected non-negative number')),
};
export const lhmmChainSchema = z.object({
  ...chainBase,
  A: z.array(z.array(num.refine((v) => v >= 0, 'expected probability'))),
});
export const tplhmmChainSchema = z.object({
  ...chainBase,
  featureDim: int.min(1),
  W: z.array(z.array(z.array(num))),
});

/** Shape checks of one chain at JSON path `at` of `file`. */
export function checkChain(
  file: string,
  at: string,
  ch: LhmmParams | TplhmmParams,
  kind: 'lhmm' | 'tplhmm',
  dim?: number,
): void {
  const N = ch.nStates;
  const fail = (where: string, expected: string, found?: string) => {
    throw new FormatError(file, `${at}.${where}`, expected, found);
  };
  for (const key of ['succ', 'means', 'sds', 'pi'] as const)
    if (ch[key].length !== N) fail(key, `${N} entries (nStates)`, String(ch[key].length));
  let piSum = 0;
  for (const p of ch.pi) piSum += p;
  if (Math.abs(piSum - 1) > 1e-3) fail('pi', 'a distribution (sum 1)', `sum ${piSum}`);
  for (let i = 0; i < N; i++) {
    const row = ch.succ[i];
    if (row.length === 0) fail(`succ[${i}]`, 'at least one successor');
    const seen = new Set<number>();
    for (let k = 0; k < row.length; k++) {
      if (row[k] >= N) fail(`succ[${i}][${k}]`, `a state index < ${N}`, String(row[k]));
      if (seen.has(row[k])) fail(`succ[${i}][${k}]`, 'distinct successors', `repeated ${row[k]}`);
      seen.add(row[k]);
    }
  }
  if (kind === 'lhmm') {
    const A = (ch as LhmmParams).A;
    if (A.length !== N) fail('A', `${N} rows`, String(A.length));
    for (let i = 0; i < N; i++) {
      if (A[i].length !== ch.succ[i].length)
        fail(`A[${i}]`, `${ch.succ[i].length} entries (succ[${i}])`, String(A[i].length));
      const s = A[i].reduce((a, b) => a + b, 0);
      if (Math.abs(s - 1) > 1e-3) fail(`A[${i}]`, 'a distribution (sum 1)', `sum ${s}`);
    }
  } else {
    const tp = ch as TplhmmParams;
    if (dim !== undefined && tp.featureDim !== dim)
      fail('featureDim', `${dim} (features.names)`, String(tp.featureDim));
    if (tp.W.length !== N) fail('W', `${N} rows`, String(tp.W.length));
    for (let i = 0; i < N; i++) {
      if (tp.W[i].length !== ch.succ[i].length)
        fail(`W[${i}]`, `${ch.succ[i].length} entries (succ[${i}])`, String(tp.W[i].length));
      for (let k = 0; k < tp.W[i].length; k++)
        if (tp.W[i][k].length !== tp.featureDim)
          fail(`W[${i}][${k}]`, `${tp.featureDim} weights`, String(tp.W[i][k].length));
    }
  }
}

/** `chains` has one chain per stream, each passing checkChain. */
export function checkStreamChains(
  file: string,
  at: string,
  chains: readonly (LhmmParams | TplhmmParams)[],
  kind: 'lhmm' | 'tplhmm',
  streams: number,
  dim?: number,
): void {
  if (chains.length !== streams)
    throw new FormatError(file, `${at}.chains`, `${streams} chains`, String(chains.length));
  for (const [c, ch] of chains.entries()) checkChain(file, `${at}.chains[${c}]`, ch, kind, dim);
}

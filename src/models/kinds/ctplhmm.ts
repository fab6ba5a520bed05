/**
 * CTPLHMM (paper section 3 "Isolated and joint modeling", algorithms.md 3.3): the streams' TPLHMMs
 * coupled through U[c][d]; synthesized by ancestral sampling (coupled/ancestral.ts). A generator without
 * one is synthesized with its TPLHMM.
 */
import { z } from 'zod';
import { FormatError } from '../../core/errors.ts';
import { ancestralPathInto, ancestralSampler } from '../coupled/ancestral.ts';
import { compileCoupledModel } from '../coupled-tplhmm.ts';
import type { CtplhmmParams } from '../model-types.ts';
import { checkStreamChains, num, tplhmmChainSchema } from './chain-schemas.ts';
import type { ModelKind } from './model-kind.ts';

export const ctplhmmKind: ModelKind<CtplhmmParams> = {
  id: 'ctplhmm',
  label: 'CTPLHMM',
  description: 'CTPLHMM (coupled, audio-driven)',
  schema: z
    .object({ chains: z.array(tplhmmChainSchema), U: z.array(z.array(z.array(z.array(num)))) })
    .nullable(),
  required: false,
  fallback: 'tplhmm',
  usesContext: true,
  sway: 'tplhmm',
  check(ct, { file, at, streams, featureDim }) {
    const C = ct.chains.length;
    checkStreamChains(file, at, ct.chains, 'tplhmm', streams, featureDim);
    if (ct.U.length !== C) throw new FormatError(file, `${at}.U`, `${C} entries`, String(ct.U.length));
    for (let c = 0; c < C; c++) {
      if (ct.U[c].length !== C)
        throw new FormatError(file, `${at}.U[${c}]`, `${C} entries`, String(ct.U[c].length));
      for (let d = 0; d < C; d++) {
        const u = ct.U[c][d];
        const rows = c === d ? 0 : ct.chains[d].nStates;
        if (u.length !== rows)
          throw new FormatError(file, `${at}.U[${c}][${d}]`, `${rows} rows`, String(u.length));
        for (let a = 0; a < u.length; a++)
          if (u[a].length !== ct.chains[c].nStates)
            throw new FormatError(
              file,
              `${at}.U[${c}][${d}][${a}]`,
              `${ct.chains[c].nStates} entries`,
              String(u[a].length),
            );
      }
    }
  },
  chains: (p) => p.chains,
  compile(p) {
    const sampler = ancestralSampler(compileCoupledModel(p).structure);
    return {
      means: p.chains.map((ch) => Float64Array.from(ch.means)),
      sample: (phi, stride, a, T, rng, init, states) =>
        ancestralPathInto(sampler, phi, a, stride, T, rng, init, states, a),
    };
  },
};

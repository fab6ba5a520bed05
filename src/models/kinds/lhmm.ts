/** LHMM (paper section 3): one loop HMM per stream with constant transitions; ignores the audio. */
import { z } from 'zod';
import { FormatError } from '../../core/errors.ts';
import type { Rng } from '../../core/prng.ts';
import { sampleChainsInto, samplerChains } from '../chain-sampler.ts';
import type { LhmmParams, TplhmmParams } from '../model-types.ts';
import { checkStreamChains, lhmmChainSchema } from './chain-schemas.ts';
import type { KindSampler, ModelKind } from './model-kind.ts';

export interface LhmmModel {
  chains: LhmmParams[];
  /** The emission template each stream was fitted with (train-generators.ts). */
  templates: string[];
}

/** Independent chains, one forked Rng per stream (rng.fork(c)), as the TPLHMM. */
export function chainsSampler(chains: readonly LhmmParams[] | readonly TplhmmParams[]): KindSampler {
  const f = samplerChains(chains);
  const rngs: Rng[] = [];
  return {
    means: f.map((ch) => ch.means),
    sample(phi, stride, a, T, rng, init, states) {
      for (let c = 0; c < f.length; c++) rngs[c] = rng.fork(c);
      sampleChainsInto(f, phi, stride, T, rngs, init, states, a);
    },
  };
}

export const lhmmKind: ModelKind<LhmmModel> = {
  id: 'lhmm',
  label: 'LHMM',
  description: 'LHMM (phones only)',
  schema: z.object({ chains: z.array(lhmmChainSchema), templates: z.array(z.string()) }).nullable(),
  required: true,
  usesContext: false,
  sway: 'lhmm',
  check(p, { file, at, streams }) {
    if (p.chains.length !== streams)
      throw new FormatError(file, `${at}.chains`, `${streams} chains`, String(p.chains.length));
    if (p.templates.length !== streams)
      throw new FormatError(file, `${at}.templates`, `${streams} names`, String(p.templates.length));
    checkStreamChains(file, at, p.chains, 'lhmm', streams);
  },
  chains: (p) => p.chains,
  compile: (p) => chainsSampler(p.chains),
};

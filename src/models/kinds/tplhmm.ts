/** TPLHMM (paper eq. 1): the loop chains' transitions a softmax of the audio context phi_t. */
import { z } from 'zod';
import type { TplhmmParams } from '../model-types.ts';
import { checkStreamChains, tplhmmChainSchema } from './chain-schemas.ts';
import { chainsSampler } from './lhmm.ts';
import type { ModelKind } from './model-kind.ts';

export interface TplhmmModel {
  chains: TplhmmParams[];
}

export const tplhmmKind: ModelKind<TplhmmModel> = {
  id: 'tplhmm',
  label: 'TPLHMM',
  description: 'TPLHMM (audio-driven)',
  schema: z.object({ chains: z.array(tplhmmChainSchema) }).nullable(),
  required: true,
  usesContext: true,
  sway: 'tplhmm',
  check: (p, { file, at, streams, featureDim }) =>
    checkStreamChains(file, at, p.chains, 'tplhmm', streams, featureDim),
  chains: (p) => p.chains,
  compile: (p) => chainsSampler(p.chains),
};

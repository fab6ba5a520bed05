/** The built-in study designs, registered once; import the kit's designs from here. */
import { likert } from './likert.ts';
import { mos } from './mos.ts';
import { pairwise } from './pairwise.ts';
import { registerDesign } from './registry.ts';

registerDesign(pairwise);
registerDesign(likert);
registerDesign(mos);

export { designIds, findDesign, getDesign, registerDesign, unregisterDesign } from './registry.ts';
export type * from './design.ts';

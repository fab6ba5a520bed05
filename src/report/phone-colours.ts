import { PHONES } from '../core/phonemes.ts';

/**
 * One fixed colour per phone, in PHONES order (sil light grey), so that every figure (corpus episodes,
 * synthesized curves, real-laugh transcriptions) reads the same.
 */
const PHONE_COLOURS = [
  '#e6e6e6',
  '#17becf',
  '#8c564b',
  '#bcbd22',
  '#7f7f7f',
  '#ff7f0e',
  '#2ca02c',
  '#9467bd',
  '#e377c2',
  '#393b79',
  '#d62728',
  '#1f77b4',
];

/** The Vega-Lite colour scale of a phone field. */
export const PHONE_COLOUR_SCALE = { domain: [...PHONES], range: PHONE_COLOURS };

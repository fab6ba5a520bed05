/**
 * The page's question renderers, found by file: every module in this folder that exports `renderer`
 * is registered under its id, so a design with a new kind of question adds one file here.
 */
import type { QuestionRenderer } from './renderer.ts';

const modules = import.meta.glob<{ renderer?: QuestionRenderer }>('./*.ts', { eager: true });
const renderers = new Map<string, QuestionRenderer>();
for (const m of Object.values(modules)) if (m.renderer) renderers.set(m.renderer.id, m.renderer);

export function getRenderer(id: string): QuestionRenderer {
  const r = renderers.get(id);
  if (!r)
    throw new Error(
      `This page has no question renderer "${id}" (it has ${[...renderers.keys()].join(', ')}).`,
    );
  return r;
}

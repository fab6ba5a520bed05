import { readFileSync } from 'node:fs';
import { dirname, resolve } from 'node:path';
import { describe, expect, it } from 'vitest';

/**
 * The core (what `laughmotion` exports) must run in Node, a worker and the page: walk its static
 * import graph from src/index.ts and check that nothing in it imports Node built-ins, three.js or
 * touches the DOM.
 */
function importGraph(entry: string): Map<string, string> {
  const seen = new Map<string, string>();
  const todo = [resolve(entry)];
  while (todo.length > 0) {
    const file = todo.pop()!;
    if (seen.has(file)) continue;
    const text = readFileSync(file, 'utf8');
    seen.set(file, text);
    const specs = [...text.matchAll(/^\s*(?:import|export)\s[^'"]*?from\s+['"]([^'"]+)['"]/gm)].map(
      (m) => m[1],
    );
    for (const spec of specs) if (spec.startsWith('.')) todo.push(resolve(dirname(file), spec));
  }
  return seen;
}

describe('core boundary', () => {
  const graph = importGraph('src/index.ts');

  it('covers the core modules', () => {
    const files = [...graph.keys()].map((f) => f.replace(/.*\/src\//, ''));
    for (const part of ['formats/', 'analysis/', 'models/', 'synthesis/', 'transcription/', 'evaluation/'])
      expect(files.some((f) => f.startsWith(part))).toBe(true);
  });

  it('imports no Node built-ins, no three.js and uses no DOM globals', () => {
    const offenders: string[] = [];
    for (const [file, text] of graph) {
      const code = text.replace(/\/\*[\s\S]*?\*\//g, '').replace(/\/\/.*$/gm, '');
      if (/from\s+['"](node:|fs['"]|path['"]|os['"]|worker_threads)/.test(code))
        offenders.push(`${file}: node`);
      if (/from\s+['"]three/.test(code)) offenders.push(`${file}: three`);
      if (/\b(document|window)\.\w/.test(code)) offenders.push(`${file}: DOM`);
    }
    expect(offenders).toEqual([]);
  });
});

import { readdirSync, readFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { describe, expect, it } from 'vitest';

/** src/study/*.ts (manifest, design, assignment, analysis, figures) must run anywhere: no Node, three.js or DOM. */
function importGraph(entries: string[]): Map<string, string> {
  const seen = new Map<string, string>();
  const todo = entries.map((e) => resolve(e));
  while (todo.length > 0) {
    const file = todo.pop()!;
    if (seen.has(file)) continue;
    const text = readFileSync(file, 'utf8');
    seen.set(file, text);
    for (const m of text.matchAll(/^\s*(?:import|export)\s[^'"]*?from\s+['"]([^'"]+)['"]/gm))
      if (m[1].startsWith('.')) todo.push(resolve(dirname(file), m[1]));
  }
  return seen;
}

describe('study core boundary', () => {
  it('imports no Node built-ins, no three.js and uses no DOM globals', () => {
    const dir = 'src/study';
    const entries = readdirSync(dir)
      .filter((f) => f.endsWith('.ts'))
      .map((f) => join(dir, f));
    expect(entries.length).toBeGreaterThanOrEqual(7);
    const offenders: string[] = [];
    for (const [file, text] of importGraph(entries)) {
      const code = text.replace(/\/\*[\s\S]*?\*\//g, '').replace(/\/\/.*$/gm, '');
      if (/from\s+['"](node:|fs['"]|path['"]|os['"]|fastify|sql\.js|@fastify)/.test(code))
        offenders.push(`${file}: node`);
      if (/from\s+['"]three/.test(code)) offenders.push(`${file}: three`);
      if (/\b(document|window|localStorage)\.\w/.test(code)) offenders.push(`${file}: DOM`);
    }
    expect(offenders).toEqual([]);
  });
});

import { readdirSync, readFileSync, statSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';

/** README's "Where things are" names every folder of src/, and every src/ path it names exists. */
const REPO = path.resolve(import.meta.dirname, '../..');

function folders(dir: string): string[] {
  return readdirSync(path.join(REPO, dir))
    .filter((f) => statSync(path.join(REPO, dir, f)).isDirectory())
    .flatMap((f) => [`${dir}/${f}/`, ...folders(`${dir}/${f}`)]);
}

describe("README's Where things are", () => {
  const readme = readFileSync(path.join(REPO, 'README.md'), 'utf8');
  const section = readme.slice(
    readme.indexOf('## Where things are'),
    readme.indexOf('\n## ', readme.indexOf('## Where things are') + 3),
  );
  const named = [...section.matchAll(/`(src\/[^`\s]*)`/g)].map((m) => m[1]);

  it('lists every folder of src/', () => {
    const listed = new Set(named.filter((p) => p.endsWith('/')));
    expect(folders('src').filter((f) => !listed.has(f))).toEqual([]);
  });

  it('names only paths that exist', () => {
    expect(named.filter((p) => !statSync(path.join(REPO, p), { throwIfNoEntry: false }))).toEqual([]);
  });
});

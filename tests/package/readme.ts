import { readFileSync } from 'node:fs';
import path from 'node:path';

const REPO = path.resolve(import.meta.dirname, '../..');

/** The fenced block of README.md (language `lang`) that contains `marker`. */
export function readmeBlock(lang: string, marker: string): string {
  const readme = readFileSync(path.join(REPO, 'README.md'), 'utf8');
  const blocks = [...readme.matchAll(/```(\w+)\n([\s\S]*?)```/g)].filter((m) => m[1] === lang);
  const found = blocks.find((m) => m[2].includes(marker));
  if (!found) throw new Error(`README.md has no \`\`\`${lang} block containing ${marker}`);
  return found[2];
}

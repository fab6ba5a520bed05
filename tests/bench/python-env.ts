/**
 * The benchmarks' Python baselines (Praat via parselmouth, hmmlearn) run in the project's own
 * venv (.venv, git-ignored), which this creates and pip-installs into on first use.
 */
import { execFileSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { join, resolve } from 'node:path';

export const REPO = resolve(import.meta.dirname, '../..');
export const VENV_PYTHON = join(REPO, '.venv/bin/python');

/** Null when `imports` (a Python import list) works in the venv, else why the baseline is skipped. */
export function ensurePythonModules(imports: string, pipPackages: readonly string[]): string | null {
  const probe = () => {
    try {
      execFileSync(VENV_PYTHON, ['-c', `import ${imports}`], { stdio: 'ignore' });
      return true;
    } catch {
      return false;
    }
  };
  if (existsSync(VENV_PYTHON) && probe()) return null;
  try {
    if (!existsSync(VENV_PYTHON))
      execFileSync('python3', ['-m', 'venv', join(REPO, '.venv')], { stdio: 'ignore' });
    execFileSync(join(REPO, '.venv/bin/pip'), ['install', '-q', ...pipPackages], { stdio: 'ignore' });
  } catch (e) {
    return `pip install ${pipPackages.join(' ')} failed (${(e as Error).message.split('\n')[0]})`;
  }
  return probe() ? null : `${imports} still not importable after pip install`;
}

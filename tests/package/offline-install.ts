/**
 * Installs the packed tarball into a fresh project the way a user's `npm ci` would, but offline:
 * the project's lockfile is cut from the repository's own (same versions, resolved URLs and
 * integrity hashes), so npm takes every tarball from the cache `npm ci` filled and needs no
 * registry metadata. Only the laughmotion entry points at the local tarball.
 */
import { execFile } from 'node:child_process';
import { createHash } from 'node:crypto';
import { readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { promisify } from 'node:util';

interface LockEntry {
  version?: string;
  resolved?: string;
  integrity?: string;
  dependencies?: Record<string, string>;
  optionalDependencies?: Record<string, string>;
  peerDependencies?: Record<string, string>;
  peerDependenciesMeta?: Record<string, { optional?: boolean }>;
  [k: string]: unknown;
}

const REPO = path.resolve(import.meta.dirname, '../..');

/** Where Node would find `name` from the package at lock key `from` (walking up node_modules). */
function locate(packages: Record<string, LockEntry>, from: string, name: string): string | null {
  let base = from;
  for (;;) {
    const key = base ? `${base}/node_modules/${name}` : `node_modules/${name}`;
    if (packages[key]) return key;
    if (!base) return null;
    const i = base.lastIndexOf('/node_modules/');
    base = i < 0 ? '' : base.slice(0, i);
  }
}

/**
 * Writes package.json and package-lock.json for a project depending on the tarball and on
 * `extra` (names the repository has installed), then runs `npm ci --offline`.
 */
export async function installOffline(dir: string, tarball: string, extra: string[] = []): Promise<void> {
  const lock = JSON.parse(readFileSync(path.join(REPO, 'package-lock.json'), 'utf8')) as {
    packages: Record<string, LockEntry>;
  };
  const pkgJson = JSON.parse(readFileSync(path.join(REPO, 'package.json'), 'utf8')) as {
    name: string;
    version: string;
    dependencies: Record<string, string>;
    peerDependencies: Record<string, string>;
    peerDependenciesMeta: Record<string, { optional?: boolean }>;
    bin: Record<string, string>;
    engines: Record<string, string>;
  };
  const tgz = path.relative(dir, tarball);
  const integrity = `sha512-${createHash('sha512').update(readFileSync(tarball)).digest('base64')}`;
  const out: Record<string, LockEntry> = {};
  const visit = (key: string) => {
    if (out[key]) return;
    const e = lock.packages[key];
    if (!e) throw new Error(`package-lock.json has no ${key}`);
    const {
      dev: _d,
      devOptional: _o,
      peer: _p,
      ...rest
    } = e as LockEntry & { dev?: boolean; devOptional?: boolean; peer?: boolean };
    out[key] = rest;
    for (const dep of [...Object.keys(e.dependencies ?? {}), ...Object.keys(e.optionalDependencies ?? {})]) {
      const k = locate(lock.packages, key, dep);
      if (k) visit(k);
      else if (!e.optionalDependencies?.[dep]) throw new Error(`${key}: ${dep} not in the lockfile`);
    }
  };
  const deps: Record<string, string> = { laughmotion: `file:${tgz}` };
  for (const d of Object.keys(pkgJson.dependencies)) visit(`node_modules/${d}`);
  for (const d of extra) {
    visit(`node_modules/${d}`);
    deps[d] = lock.packages[`node_modules/${d}`].version as string;
  }
  out['node_modules/laughmotion'] = {
    version: pkgJson.version,
    resolved: `file:${tgz}`,
    integrity,
    license: 'MIT',
    dependencies: pkgJson.dependencies,
    bin: pkgJson.bin,
    engines: pkgJson.engines,
    peerDependencies: pkgJson.peerDependencies,
    peerDependenciesMeta: pkgJson.peerDependenciesMeta,
  };
  const project = { name: path.basename(dir), private: true, type: 'module', dependencies: deps };
  writeFileSync(path.join(dir, 'package.json'), `${JSON.stringify(project, null, 2)}\n`);
  writeFileSync(
    path.join(dir, 'package-lock.json'),
    `${JSON.stringify({ name: project.name, lockfileVersion: 3, requires: true, packages: { '': { name: project.name, dependencies: deps }, ...out } }, null, 2)}\n`,
  );
  await promisify(execFile)('npm', ['ci', '--offline', '--no-audit', '--no-fund', '--loglevel=error'], {
    cwd: dir,
    env: { ...process.env, npm_config_update_notifier: 'false' },
  });
}

/**
 * `npm run study:serve -- --study study/<name> [--port 8080] [--host 127.0.0.1] [--admin-token T] [--no-build]
 *   [--sessions-per-ip N] [--requests-per-ip N] [--trust-proxy ADDR]`
 * (--trust-proxy: the reverse proxy's address, e.g. 127.0.0.1, so rate limits see the clients' addresses.)
 * Serves the built study page, the stimuli and the API (src/study/node/server.ts); prints the admin
 * token for the export. Builds the page first when dist/study.html is missing.
 */
import { execFileSync } from 'node:child_process';
import { randomBytes } from 'node:crypto';
import { existsSync } from 'node:fs';
import path from 'node:path';
import { parseArgs } from 'node:util';
import { FormatError } from '../core/errors.ts';
import { loadManifest } from '../study/node/prepare.ts';
import { buildStudyServer, DEFAULT_LIMITS } from '../study/node/server.ts';
import { openStudyStore, studyPaths, takeLock } from '../study/node/study-files.ts';

const { values: v } = parseArgs({
  options: {
    study: { type: 'string' },
    port: { type: 'string', default: '8080' },
    host: { type: 'string', default: '127.0.0.1' },
    'admin-token': { type: 'string' },
    'no-build': { type: 'boolean', default: false },
    dist: { type: 'string', default: 'dist' },
    'sessions-per-ip': { type: 'string' },
    'requests-per-ip': { type: 'string' },
    'trust-proxy': { type: 'string' },
  },
});

async function main(): Promise<void> {
  if (!v.study)
    throw new RangeError(
      'usage: npm run study:serve -- --study study/<name> [--port 8080] [--host 127.0.0.1]',
    );
  const dir = v.study;
  const m = loadManifest(dir);
  const files = studyPaths(dir);
  const dist = path.resolve(v.dist!);
  if (!existsSync(path.join(dist, 'study.html')) && !v['no-build']) {
    console.log('building the page (vite build) ...');
    execFileSync(path.resolve('node_modules/.bin/vite'), ['build', '--logLevel', 'warn'], {
      stdio: 'inherit',
    });
  }
  const port = Number(v.port);
  if (!Number.isInteger(port) || port < 0 || port > 65535)
    throw new RangeError(`--port: expected 0..65535, found ${v.port}`);
  const store = await openStudyStore(dir, m);
  if (store.replayed)
    console.log(`replayed ${store.replayed} journal events the database file did not have yet`);
  const adminToken = v['admin-token'] ?? randomBytes(24).toString('base64url');
  const limits = { ...DEFAULT_LIMITS };
  if (v['sessions-per-ip'])
    limits.sessionsPerIp = { max: Number(v['sessions-per-ip']), windowMs: 10 * 60_000 };
  const app = await buildStudyServer({
    studyDir: dir,
    manifest: m,
    store,
    adminToken,
    pageDir: dist,
    limits,
    logger: false,
  });
  const addr = await app.listen({ port, host: v.host });
  const release = takeLock(dir, addr);
  const c = store.counts();
  console.log(
    `study "${m.name}" (${m.design}, ${m.samples.length} samples): ${c.participants} participants so far, ${c.finished} finished`,
  );
  console.log(m.dataNote);
  console.log(`participants: ${addr}/`);
  console.log(`admin token:  ${adminToken}`);
  console.log(
    `export:       curl -H "Authorization: Bearer ${adminToken}" "${addr}/api/admin/export?format=csv" -o answers.csv`,
  );
  console.log(`stored in ${files.db} (+ ${path.basename(files.journal)}); Ctrl-C stops`);
  const stop = async () => {
    release();
    await app.close();
    store.close();
    process.exit(0);
  };
  process.on('SIGINT', stop);
  process.on('SIGTERM', stop);
}

main().catch((e) => {
  if (e instanceof FormatError || e instanceof RangeError) {
    process.stderr.write(`${e.message}\n`);
    process.exit(1);
  }
  throw e;
});

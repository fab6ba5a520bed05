/**
 * `npm run study:serve -- --study study/<name> [--port 8080] [--host 127.0.0.1] [--admin-token T] [--no-build]
 *   [--sessions-per-ip N] [--requests-per-ip N] [--trust-proxy ADDR]`
 * Serves the built study page, the stimuli and the API (src/study/node/server.ts); prints the admin
 * token for the export (or takes it from --admin-token / $STUDY_ADMIN_TOKEN). Builds the page first
 * when dist/study.html is missing or older than the page's sources. --trust-proxy: the reverse proxy's
 * address (e.g. 127.0.0.1), so the rate limits see the clients' addresses.
 */
import { execFileSync } from 'node:child_process';
import { randomBytes } from 'node:crypto';
import { existsSync, readdirSync, statSync } from 'node:fs';
import path from 'node:path';
import { parseArgs } from 'node:util';
import { FormatError } from '../core/errors.ts';
import { loadManifest } from '../study/node/prepare.ts';
import { buildStudyServer, DEFAULT_LIMITS } from '../study/node/server.ts';
import { openStudyStore, serverLock, studyPaths, takeLock } from '../study/node/study-files.ts';

const USAGE =
  'usage: npm run study:serve -- --study study/<name> [--port 8080] [--host 127.0.0.1] [--admin-token T]\n' +
  '         [--no-build] [--dist dist] [--sessions-per-ip N] [--requests-per-ip N] [--trust-proxy ADDR]';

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

function count(name: string, s: string, min: number, max: number): number {
  const n = Number(s);
  if (!Number.isInteger(n) || n < min || n > max)
    throw new RangeError(`--${name}: expected an integer ${min}..${max}, found ${s}\n${USAGE}`);
  return n;
}

/** Newest modification time of the page's own sources (its build is stale when older). */
function newestSource(): number {
  let t = 0;
  const walk = (p: string) => {
    if (!existsSync(p)) return;
    const st = statSync(p);
    if (st.isDirectory()) for (const f of readdirSync(p)) walk(path.join(p, f));
    else t = Math.max(t, st.mtimeMs);
  };
  for (const p of [
    'public/study.html',
    'public/study.ts',
    'public/admin.html',
    'public/admin.ts',
    'src/app/study',
  ])
    walk(p);
  return t;
}

async function main(): Promise<void> {
  if (!v.study) throw new RangeError(USAGE);
  const dir = v.study;
  const m = loadManifest(dir);
  const files = studyPaths(dir);
  const held = serverLock(dir);
  if (held) throw new RangeError(`${dir} is already served by process ${held.pid} at ${held.url}`);
  const port = count('port', v.port!, 0, 65535);
  const limits = { ...DEFAULT_LIMITS };
  if (v['sessions-per-ip'])
    limits.sessionsPerIp = {
      max: count('sessions-per-ip', v['sessions-per-ip'], 1, 1e9),
      windowMs: 10 * 60_000,
    };
  if (v['requests-per-ip'])
    limits.requestsPerIp = { max: count('requests-per-ip', v['requests-per-ip'], 1, 1e9), windowMs: 60_000 };
  const dist = path.resolve(v.dist!);
  const page = path.join(dist, 'study.html');
  if (!v['no-build'] && (!existsSync(page) || statSync(page).mtimeMs < newestSource())) {
    console.log('building the page (vite build) ...');
    execFileSync(path.resolve('node_modules/.bin/vite'), ['build', '--outDir', dist, '--logLevel', 'warn'], {
      stdio: 'inherit',
    });
  }
  const store = await openStudyStore(dir, m);
  if (store.replayed)
    console.log(`replayed ${store.replayed} journal events the database file did not have yet`);
  const adminToken =
    v['admin-token'] ?? process.env.STUDY_ADMIN_TOKEN ?? randomBytes(24).toString('base64url');
  const simulatorToken = randomBytes(32).toString('base64url');
  const app = await buildStudyServer({
    studyDir: dir,
    manifest: m,
    store,
    adminToken,
    simulatorToken,
    pageDir: dist,
    limits,
    trustProxy: v['trust-proxy'],
    logger: false,
  });
  let addr: string;
  try {
    addr = await app.listen({ port, host: v.host });
  } catch (e) {
    store.close();
    throw new RangeError(`cannot listen on ${v.host}:${port}: ${(e as Error).message}`);
  }
  const release = takeLock(dir, addr, simulatorToken);
  const c = store.counts();
  console.log(
    `study "${m.name}" (${m.design}, ${m.samples.length} samples): ${c.participants} participants so far, ${c.finished} finished`,
  );
  console.log(m.dataNote);
  console.log(`participants: ${addr}/`);
  console.log(`admin page:   ${addr}/admin.html`);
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

/**
 * `npm run study -- <command> ...`: the perceptual-study kit (paper section 4.2; designs in src/study/designs).
 * See src/study/README.md.
 */
import { writeFileSync } from 'node:fs';
import path from 'node:path';
import { parseArgs } from 'node:util';
import { FormatError } from '../core/errors.ts';
import { designIds, findDesign } from '../study/designs/index.ts';
import { writeAnalysis, storeAnalysis } from '../study/node/analyze.ts';
import { loadManifest, prepareStudy } from '../study/node/prepare.ts';
import { buildStudyServer, exportCsv } from '../study/node/server.ts';
import { injectCall, simulateParticipants, httpCall } from '../study/node/simulate.ts';
import { openStudyStore, serverLock, studyPaths } from '../study/node/study-files.ts';

const USAGE = `usage: npm run study -- <command> [options]
  prepare  --bundle models/default.json --corpus data/corpus --test-subject s3 --design ${designIds().join('|')}
           --out study/<name> [--seed N] [--episodes ep1,ep2,...] [--force]
  simulate --study study/<name> [--participants 120] [--seed N] [--url http://host:port]
  analyze  --study study/<name> [--out reports] [--real-only] [--include-unfinished]
  export   --study study/<name> [--format csv|json] [--out FILE]`;

function fail(msg: string): never {
  process.stderr.write(`${msg}\n\n${USAGE}\n`);
  process.exit(2);
}

const [command, ...rest] = process.argv.slice(2);
const { values: v } = parseArgs({
  args: rest,
  options: {
    bundle: { type: 'string', default: 'models/default.json' },
    corpus: { type: 'string', default: 'data/corpus' },
    'test-subject': { type: 'string', default: 's3' },
    design: { type: 'string' },
    out: { type: 'string' },
    seed: { type: 'string', default: '1' },
    episodes: { type: 'string' },
    force: { type: 'boolean', default: false },
    study: { type: 'string' },
    participants: { type: 'string', default: '120' },
    url: { type: 'string' },
    'real-only': { type: 'boolean', default: false },
    'include-unfinished': { type: 'boolean', default: false },
    format: { type: 'string', default: 'csv' },
  },
});

function int(name: string, s: string, min: number): number {
  const n = Number(s);
  if (!Number.isInteger(n) || n < min) fail(`--${name}: expected an integer >= ${min}, found "${s}"`);
  return n;
}

async function main(): Promise<void> {
  if (command === 'prepare') {
    if (!v.design || !findDesign(v.design))
      fail(`--design: expected one of ${designIds().join(', ')}${v.design ? `, found "${v.design}"` : ''}`);
    if (!v.out) fail('--out study/<name> is required');
    const m = await prepareStudy({
      bundle: v.bundle!,
      corpus: v.corpus!,
      testSubject: v['test-subject']!,
      design: v.design,
      out: v.out,
      seed: int('seed', v.seed!, 0),
      episodes: v.episodes?.split(',').filter(Boolean),
      force: v.force,
      log: (l) => console.log(l),
    });
    const durs = m.samples.map((s) => `${s.episode.id} ${s.durationS.toFixed(1)} s`).join(', ');
    console.log(
      `\n${m.design} study "${m.name}": ${m.samples.length} samples (${durs}); paper: 9, 10, 18, 26, 27 s`,
    );
    console.log(`conditions: ${m.conditions.map((c) => c.label).join(' vs ')}`);
    console.log(m.dataNote);
    console.log(`wrote ${path.join(v.out, 'manifest.json')} and ${path.join(v.out, 'stimuli/')}`);
    console.log(`next: npm run study:serve -- --study ${v.out}`);
    return;
  }
  if (!v.study) fail('--study study/<name> is required');
  const dir = v.study;
  const m = loadManifest(dir);
  const files = studyPaths(dir);
  if (command === 'simulate') {
    const count = int('participants', v.participants!, 1);
    const seed = int('seed', v.seed!, 0);
    const lock = serverLock(dir);
    if (v.url || lock) {
      const url = v.url ?? lock!.url;
      console.log(
        `posting ${count} simulated participants to ${url} (the running server's rate limits apply)`,
      );
      // The server started on this study wrote its simulator credential into the study's lock file.
      const token = lock && lock.url === url ? lock.simulatorToken : undefined;
      if (!token)
        console.log(
          'no simulator credential for that server (not started on this study): it will refuse simulated participants',
        );
      const r = await simulateParticipants(m, httpCall(url, token), count, seed);
      console.log(`done: ${r.finished} simulated participants finished, ${r.answers} answers`);
      return;
    }
    const store = await openStudyStore(dir, m);
    // In-process server with the real routes; limits raised because every participant comes from one address.
    const app = await buildStudyServer({
      studyDir: dir,
      manifest: m,
      store,
      adminToken: 'simulation-only',
      pageDir: null,
      limits: {
        sessionsPerIp: { max: 1e9, windowMs: 60_000 },
        requestsPerIp: { max: 1e9, windowMs: 60_000 },
        responsesPerToken: { max: 30, windowMs: 60_000 },
      },
    });
    const t0 = Date.now();
    const r = await simulateParticipants(m, injectCall(app), count, seed);
    await app.close();
    store.close();
    console.log(
      `simulated ${r.finished} participants (${r.answers} answers) through the API in ${((Date.now() - t0) / 1000).toFixed(1)} s; stored in ${files.db}`,
    );
    console.log(
      'They are flagged simulated: analyze titles every figure with them "SIMULATED participants".',
    );
    return;
  }
  const store = await openStudyStore(dir, m, { readOnly: true });
  if (command === 'analyze') {
    const a = storeAnalysis(m, store, { realOnly: v['real-only'], finishedOnly: !v['include-unfinished'] });
    const out = await writeAnalysis(m, a, v.out ?? 'reports');
    console.log(out.text);
    console.log(`\nwrote ${out.files.join(', ')}`);
    return;
  }
  if (command === 'export') {
    const rows = store.exportRows();
    const text = v.format === 'json' ? `${JSON.stringify(rows, null, 1)}\n` : exportCsv(rows);
    const out = v.out ?? path.join(dir, `export.${v.format === 'json' ? 'json' : 'csv'}`);
    writeFileSync(out, text);
    console.log(`wrote ${rows.length} answers to ${out}`);
    return;
  }
  fail(`unknown command "${command ?? ''}"`);
}

main().catch((e) => {
  if (e instanceof FormatError || e instanceof RangeError) {
    process.stderr.write(`${e.message}\n`);
    process.exit(1);
  }
  throw e;
});

/**
 * The study server under load as it runs in the field: `study:serve` in its own process, participants
 * over HTTP at concurrency 50 (sign-up, 5 pairwise trials, finish: 7 writes each), on a fresh study of
 * 200 and of 2,000 participants. Figures: requests/s, p99 latency over the whole run and over its last
 * tenth (the cost of a write once the study is big), and the check that every acknowledged answer is
 * stored once. Done when throughput holds within 15 % from 200 to 2,000 and p99 <= 300 ms.
 * `--quick`: 50 and 500 participants.
 */
import { rmSync } from 'node:fs';
import { makeStudyDir } from '../study/fixture.ts';
import { type LoadResult, quantile, runLoad } from '../study/load/driver.ts';
import { freePort, startServer, stopServer } from '../study/load/server-process.ts';
import { checkRun } from '../study/load/verify.ts';
import type { Bench, BenchFigure } from './bench-api.ts';

const CONCURRENCY = 50;

function window(r: LoadResult, from: number) {
  const t0 = r.seconds * from;
  const xs = r.latencies.filter((x) => x.at >= t0);
  return {
    rps: xs.length / (r.seconds - t0),
    p99: quantile(
      xs.map((x) => x.ms),
      0.99,
    ),
  };
}

async function loadRun(participants: number) {
  const { dir, manifest } = makeStudyDir('pairwise', 5);
  try {
    const server = await startServer(dir, await freePort());
    const r = await runLoad({ baseUrl: () => server.url, participants, concurrency: CONCURRENCY });
    await stopServer(server);
    const check = await checkRun(dir, manifest, r);
    return { r, check, stderr: server.stderr.join('') };
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

const bench: Bench = async ({ quick }) => {
  const sizes = quick ? [50, 500] : [200, 2000];
  const figures: BenchFigure[] = [];
  const rps: number[] = [];
  for (const n of sizes) {
    const { r, check, stderr } = await loadRun(n);
    const all = r.latencies.map((x) => x.ms);
    const last = window(r, 0.9);
    const ok =
      check.opened === true &&
      check.lost === 0 &&
      check.duplicates === 0 &&
      r.refused.length === 0 &&
      r.unexpected.length === 0;
    if (!ok)
      throw new Error(
        `load run of ${n}: ${JSON.stringify({ ...check, refused: r.refused.slice(0, 3), unexpected: r.unexpected.slice(0, 3) })}\n${stderr.slice(0, 2000)}`,
      );
    const throughput = r.requests / r.seconds;
    rps.push(throughput);
    const id = `study.load.${quick ? 'quick.' : ''}${n}`;
    const note = `${r.requests} requests in ${r.seconds.toFixed(1)} s; ${check.ackedAnswers} answers acknowledged, all stored once; p50 ${quantile(all, 0.5).toFixed(1)} ms; last tenth of the run: ${last.rps.toFixed(0)} req/s, p99 ${last.p99.toFixed(0)} ms`;
    figures.push(
      {
        id: `${id}.rps`,
        label: `${n} participants at concurrency ${CONCURRENCY}: throughput`,
        value: throughput,
        unit: 'req/s',
        better: 'higher',
        note,
      },
      {
        id: `${id}.p99`,
        label: `${n} participants: p99 latency`,
        value: quantile(all, 0.99),
        unit: 'ms',
        better: 'lower',
      },
      {
        id: `${id}.last-tenth.p99`,
        label: `${n} participants: p99 latency over the last tenth of the run`,
        value: last.p99,
        unit: 'ms',
        better: 'lower',
      },
    );
  }
  figures.push({
    id: `study.load.${quick ? 'quick.' : ''}throughput-ratio`,
    label: `throughput at ${sizes[1]} / at ${sizes[0]} participants (done when >= 0.85)`,
    value: rps[1] / rps[0],
    unit: 'x',
    better: 'higher',
  });
  return figures;
};

export default bench;

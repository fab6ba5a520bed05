/**
 * The study server under load as it runs in the field: `study:serve` in its own process, participants
 * over HTTP at concurrency 50 (sign-up, 5 pairwise trials, finish: 7 writes each), on a fresh study of
 * 200 and of 2,000 participants. Figures: requests/s and p99 latency over the whole run (its start
 * includes the server's warm-up) and over its last tenth, when the study holds nearly 200 or 2,000
 * participants: the ratio of those two throughputs shows whether a write costs more in a bigger study.
 * Every acknowledged answer is checked stored once. Done when that ratio is >= 0.85 and p99 <= 300 ms.
 * `--quick`: 50 and 500 participants.
 */
import { rmSync } from 'node:fs';
import os from 'node:os';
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
    rps.push(last.rps);
    const id = `study.load.${quick ? 'quick.' : ''}${n}`;
    const note = `${r.requests} requests in ${r.seconds.toFixed(1)} s; ${check.ackedAnswers} answers acknowledged, all stored once; p50 ${quantile(all, 0.5).toFixed(1)} ms; load average during the run ${os.loadavg()[0].toFixed(1)} on ${os.cpus().length} cores`;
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
        id: `${id}.last-tenth.rps`,
        label: `${n} participants: throughput over the last tenth of the run (the study near ${n})`,
        value: last.rps,
        unit: 'req/s',
        better: 'higher',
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
    label: `throughput with ${sizes[1]} / with ${sizes[0]} participants in the study (last tenths; done when >= 0.85)`,
    value: rps[1] / rps[0],
    unit: 'x',
    better: 'higher',
  });
  return figures;
};

export default bench;

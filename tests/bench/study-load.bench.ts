/**
 * The study server under load as it runs in the field: `study:serve` in its own process, participants
 * over HTTP at concurrency 50 (sign-up, 5 pairwise trials, finish: 7 writes each), on a fresh study of
 * 200 and of 2,000 participants. Figures per run: requests/s and p50/p99 latency over every request of
 * the run (its start includes the server's warm-up), and the throughput while all 50 clients are busy
 * and the study holds half to all of its participants (from the sign-up of participant n/2 to the last
 * sign-up; after it the run drains): the ratio of that throughput at 2,000 to that at 200 shows whether
 * a write costs more in a bigger study. Done when that ratio is >= 0.85 and p99 <= 300 ms.
 * Client and server share the machine's cores (and other jobs): each run also reports the server's
 * own view, apart from the client's, the time each API request spent inside the server (its first hook
 * to the reply written: $STUDY_SERVER_TIMING, printed at close) and the server process's CPU time per
 * request (/proc, Linux) over the run and in the all-busy window (their ratio, 2,000 to 200, is the
 * study size's effect on a request's cost whatever the other jobs do), the client's CPU time, and the
 * 1-minute load average before and after. The throughput ratio reads above 1 when the 200-participant
 * window still runs code the JIT has not optimised yet. Every acknowledged answer is checked stored
 * once. `--quick`: 50 and 500 participants.
 */
import { rmSync } from 'node:fs';
import os from 'node:os';
import { parseServerTiming } from '../../src/study/node/server.ts';
import { makeStudyDir } from '../study/fixture.ts';
import { type LoadResult, quantile, runLoad } from '../study/load/driver.ts';
import { freePort, startServer, stopServer } from '../study/load/server-process.ts';
import { checkRun } from '../study/load/verify.ts';
import type { Bench, BenchFigure } from './bench-api.ts';
import { procCpuMs, procStatFields } from './proc-stat.ts';

const CONCURRENCY = 50;

/** CPU time (user + system, ms) a process has used so far; NaN where /proc is missing. */
function processCpuMs(pid: number | undefined): number {
  try {
    return procCpuMs(procStatFields(String(pid)));
  } catch {
    return Number.NaN;
  }
}

/** Every this many replies the server's CPU time is read, for the CPU per request of a window. */
const CPU_EVERY = 50;

/**
 * Throughput while every client is busy: from the sign-up of participant ⌊n/2⌋ to that of the last
 * one (a participant's first request is its sign-up). Also the server's CPU time per request in that
 * window (from the readings taken every CPU_EVERY replies), which the load around changes little: it
 * says whether a request costs the server more in a bigger study.
 */
function fullConcurrency(r: LoadResult, participants: number, cpuAt: [number, number][]) {
  const signUp = new Map<number, number>();
  for (const x of r.latencies) if (!signUp.has(x.participant)) signUp.set(x.participant, x.at);
  const t0 = signUp.get(Math.floor(participants / 2)) ?? 0;
  const t1 = signUp.get(participants - 1) ?? r.seconds;
  const xs = r.latencies.filter((x) => x.at > t0 && x.at <= t1);
  // Replies done at t0 and t1 (latencies are in completion order, as the driver counts replies).
  const i0 = r.latencies.filter((x) => x.at <= t0).length;
  const i1 = i0 + xs.length;
  const from = cpuAt.filter(([done]) => done <= i0).at(-1);
  const to = cpuAt.find(([done]) => done >= i1);
  return {
    rps: xs.length / (t1 - t0),
    p99: quantile(
      xs.map((x) => x.ms),
      0.99,
    ),
    serverCpuPerRequest: from && to && to[0] > from[0] ? (to[1] - from[1]) / (to[0] - from[0]) : Number.NaN,
  };
}

async function loadRun(participants: number) {
  const { dir, manifest } = makeStudyDir('pairwise', 5);
  try {
    const server = await startServer(dir, await freePort(), { env: { STUDY_SERVER_TIMING: '1' } });
    const load0 = os.loadavg()[0];
    const server0 = processCpuMs(server.child.pid);
    const client0 = process.cpuUsage();
    const cpuAt: [number, number][] = [];
    const r = await runLoad({
      baseUrl: () => server.url,
      participants,
      concurrency: CONCURRENCY,
      onReply: (done) => {
        if (done % CPU_EVERY === 0) cpuAt.push([done, processCpuMs(server.child.pid)]);
      },
    });
    const serverMs = processCpuMs(server.child.pid) - server0;
    const client = process.cpuUsage(client0);
    const load1 = os.loadavg()[0];
    await stopServer(server);
    const check = await checkRun(dir, manifest, r);
    const stderr = server.stderr.join('');
    return {
      r,
      check,
      stderr,
      inServer: parseServerTiming(stderr),
      serverMs,
      cpuAt,
      clientMs: (client.user + client.system) / 1000,
      load: [load0, load1],
    };
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

const bench: Bench = async ({ quick }) => {
  const sizes = quick ? [50, 500] : [200, 2000];
  const figures: BenchFigure[] = [];
  const rps: number[] = [];
  const cpu: number[] = [];
  for (const n of sizes) {
    const { r, check, stderr, inServer, serverMs, cpuAt, clientMs, load } = await loadRun(n);
    const all = r.latencies.map((x) => x.ms);
    const full = fullConcurrency(r, n, cpuAt);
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
    rps.push(full.rps);
    cpu.push(full.serverCpuPerRequest);
    const id = `study.load.${quick ? 'quick.' : ''}${n}`;
    const loadNote = `load average ${load[0].toFixed(1)} -> ${load[1].toFixed(1)} on ${os.cpus().length} cores`;
    const note = `${r.requests} requests in ${r.seconds.toFixed(1)} s; ${check.ackedAnswers} answers acknowledged, all stored once; p50 ${quantile(all, 0.5).toFixed(1)} ms; CPU per request: server ${(serverMs / r.requests).toFixed(2)} ms, client ${(clientMs / r.requests).toFixed(2)} ms; ${loadNote}`;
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
        id: `${id}.p50`,
        label: `${n} participants: p50 latency (every request)`,
        value: quantile(all, 0.5),
        unit: 'ms',
        better: 'lower',
        note: loadNote,
      },
      {
        id: `${id}.p99`,
        label: `${n} participants: p99 latency (every request)`,
        value: quantile(all, 0.99),
        unit: 'ms',
        better: 'lower',
        note: loadNote,
      },
      {
        id: `${id}.in-server.p99`,
        label: `${n} participants: p99 of the time inside the server (first hook to reply written)`,
        value: inServer?.p99 ?? Number.NaN,
        unit: 'ms',
        better: 'lower',
        note: inServer
          ? `${inServer.requests} API requests; p50 ${inServer.p50.toFixed(1)} ms, max ${inServer.max.toFixed(0)} ms; ${loadNote}`
          : 'the server printed no timing line',
      },
      {
        id: `${id}.server-cpu-per-request`,
        label: `${n} participants: the server process's CPU time per request`,
        value: serverMs / r.requests,
        unit: 'ms',
        better: 'lower',
      },
      {
        id: `${id}.full-concurrency.rps`,
        label: `${n} participants: throughput with all ${CONCURRENCY} clients busy (the study at ${n / 2}..${n})`,
        value: full.rps,
        unit: 'req/s',
        better: 'higher',
        note: loadNote,
      },
      {
        id: `${id}.full-concurrency.server-cpu-per-request`,
        label: `${n} participants: the server's CPU time per request with all ${CONCURRENCY} clients busy`,
        value: full.serverCpuPerRequest,
        unit: 'ms',
        better: 'lower',
      },
      {
        id: `${id}.full-concurrency.p99`,
        label: `${n} participants: p99 latency with all ${CONCURRENCY} clients busy`,
        value: full.p99,
        unit: 'ms',
        better: 'lower',
      },
    );
  }
  figures.push({
    id: `study.load.${quick ? 'quick.' : ''}throughput-ratio`,
    label: `throughput with ${sizes[1]} / with ${sizes[0]} participants in the study (all clients busy; done when >= 0.85)`,
    value: rps[1] / rps[0],
    unit: 'x',
    better: 'higher',
  });
  figures.push({
    id: `study.load.${quick ? 'quick.' : ''}server-cpu-ratio`,
    label: `the server's CPU time per request with ${sizes[1]} / with ${sizes[0]} participants (all clients busy; the study's size alone, whatever the load around)`,
    value: cpu[1] / cpu[0],
    unit: 'x',
    better: 'lower',
  });
  return figures;
};

export default bench;

/**
 * Study server fault runs: `study:serve` in a child process under load (driver.ts) while its storage
 * is broken for real, then the study is opened and checked (verify.ts): 0 acknowledged answers lost,
 * 0 duplicates, every 5xx truthful (nothing of it stored), the study opening afterwards.
 *   sigkill       SIGKILL under load (3 times by default), restarted on the same port (clients resend)
 *   partial-line  SIGKILL, the journal left ending in a torn line, restarted (2 times by default)
 *   disk-full     the study folder on a tmpfs shrunk to its contents plus 48 KB; enlarged again after
 *                 a dozen refusals
 *   read-only     the study folder remounted read-only for a dozen refusals
 *   immutable-db  responses.sqlite made immutable (chattr +i), the server SIGKILLed and restarted
 *                 while it is, then made mutable again
 * The last three need root (mount, chattr); `faultSupport()` says whether they can run here.
 */
import { execFileSync } from 'node:child_process';
import { appendFileSync, cpSync, mkdtempSync, readFileSync, realpathSync, rmSync, statfsSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { studyPaths } from '../../../src/study/node/study-files.ts';
import { makeStudyDir } from '../fixture.ts';
import { type LoadResult, runLoad } from './driver.ts';
import { freePort, killServer, type ServerProcess, startServer, stopServer } from './server-process.ts';
import { checkRun, type RunCheck } from './verify.ts';

export const FAULT_KINDS = ['sigkill', 'partial-line', 'disk-full', 'read-only', 'immutable-db'] as const;
export type FaultKind = (typeof FAULT_KINDS)[number];
const NEEDS_ROOT: readonly FaultKind[] = ['disk-full', 'read-only', 'immutable-db'];

const sh = (cmd: string, ...args: string[]) => execFileSync(cmd, args, { stdio: 'pipe' });

/**
 * Whether `dir` is a mount point, read from /proc/self/mountinfo (its 5th field): `mountpoint` compares
 * devices, and a folder bound onto itself on the same filesystem keeps its device, so a bind mount left
 * under another could pass for gone and the folder could not be removed.
 */
function isMountPoint(dir: string): boolean {
  const real = realpathSync(dir);
  return readFileSync('/proc/self/mountinfo', 'utf8')
    .split('\n')
    .some((line) => line.split(' ')[4] === real);
}

/** Unmounts `dir` until it is no mount point (a bind mount can be stacked under shared propagation). */
function unmountAll(dir: string): void {
  for (let i = 0; i < 16 && isMountPoint(dir); i++) sh('umount', '-l', dir);
}

let support: Record<FaultKind, true | string> | null = null;
/** Per kind: true, or why it cannot run on this machine. */
export function faultSupport(): Record<FaultKind, true | string> {
  if (support) return support;
  let root: true | string = process.getuid?.() === 0 ? true : 'needs root (mount, chattr)';
  if (root === true) {
    const probe = mkdtempSync(path.join(os.tmpdir(), 'lm-probe-'));
    try {
      sh('mount', '-t', 'tmpfs', '-o', 'size=64k', 'tmpfs', probe);
      sh('umount', probe);
      sh('touch', path.join(probe, 'f'));
      sh('chattr', '+i', path.join(probe, 'f'));
      sh('chattr', '-i', path.join(probe, 'f'));
    } catch (e) {
      root = `mount/chattr not permitted here: ${(e as Error).message.split('\n')[0]}`;
    } finally {
      rmSync(probe, { recursive: true, force: true });
    }
  }
  support = Object.fromEntries(FAULT_KINDS.map((k) => [k, NEEDS_ROOT.includes(k) ? root : true])) as Record<
    FaultKind,
    true | string
  >;
  return support;
}

export interface FaultReport {
  kind: FaultKind;
  participants: number;
  load: LoadResult;
  check: RunCheck;
  kills: number;
  /** 5xx replies (truthful refusals while the fault lasted). */
  refusals: number;
  /** Lines the server logged on stderr about storage. */
  storageLog: string[];
}

const usedBytes = (dir: string) => {
  const s = statfsSync(dir);
  return (s.blocks - s.bfree) * s.bsize;
};

export async function faultRun(
  kind: FaultKind,
  options: { participants: number; concurrency?: number; seed?: string; crashes?: number },
): Promise<FaultReport> {
  const can = faultSupport()[kind];
  if (can !== true) throw new Error(`${kind}: ${can}`);
  const made = makeStudyDir('pairwise', 5);
  const dir = mkdtempSync(path.join(os.tmpdir(), `lm-fault-${kind}-`));
  const mounted: string[] = [];
  const files = studyPaths(dir);
  const stderr: string[] = [];
  let kills = 0;
  let refusals = 0;
  const port = await freePort();
  // Snapshots every 100 ms, so faults hit the background snapshot too, not only the journal.
  const env = { STUDY_SNAPSHOT_MS: '100' };
  let server: ServerProcess | null = null;
  const start = async () => {
    server = await startServer(dir, port, { env });
  };
  const collect = (s: ServerProcess | null) => {
    if (s) stderr.push(...s.stderr);
  };
  /** SIGKILL, then `between()` while it is down, then start again (the clients resend meanwhile). */
  const crash = async (between: () => void = () => {}) => {
    const s = server;
    server = null;
    if (s) {
      await killServer(s);
      collect(s);
    }
    kills++;
    between();
    await start();
  };
  try {
    if (kind === 'disk-full') {
      sh('mount', '-t', 'tmpfs', '-o', 'size=16m,mode=0700', 'tmpfs', dir);
      mounted.push(dir);
    }
    cpSync(made.dir, dir, { recursive: true });
    await start();
    const total = options.participants * 7;
    const at = (f: number) => Math.round(total * f);
    let busy: Promise<void> = Promise.resolve();
    let faultOn = false;
    const crashes = options.crashes ?? (kind === 'sigkill' ? 3 : 2);
    let pending = 0;
    const onReply = (done: number, status: number) => {
      if (status >= 500) refusals++;
      const step = (fn: () => Promise<void> | void) => {
        busy = busy.then(fn);
      };
      switch (kind) {
        case 'sigkill':
        case 'partial-line':
          // SIGKILLs spread evenly over the run; partial-line also leaves the journal ending mid-line.
          if (kills + pending < crashes && done % Math.floor(total / (crashes + 1)) === 0) {
            pending++;
            const torn = `{"seq":${done},"at":"2026-12-17T00:00:00.000Z","type":"resp`;
            step(async () => {
              await crash(() => {
                if (kind === 'partial-line') appendFileSync(files.journal, torn);
              });
              pending--;
            });
          }
          break;
        case 'disk-full':
          if (done === at(0.2)) {
            // Room for about a quarter of the run's journal lines (~600 bytes each), then ENOSPC.
            const room = Math.min(48 * 1024, Math.max(8 * 1024, total * 150));
            const size = Math.ceil((usedBytes(dir) + room) / 4096) * 4096;
            sh('mount', '-o', `remount,size=${size}`, dir);
            faultOn = true;
          } else if (faultOn && refusals >= 12) {
            faultOn = false;
            sh('mount', '-o', 'remount,size=64m', dir);
          }
          break;
        case 'read-only':
          if (done === at(0.3)) {
            // Private, so the bind does not propagate into peer mounts and stack (one umount lifts it).
            sh('mount', '--bind', dir, dir);
            sh('mount', '--make-private', dir);
            sh('mount', '-o', 'remount,bind,ro', dir);
            mounted.push(dir);
            faultOn = true;
          } else if (faultOn && refusals >= 12) {
            faultOn = false;
            unmountAll(dir);
            mounted.pop();
          }
          break;
        case 'immutable-db':
          if (done === at(0.25)) sh('chattr', '+i', files.db);
          else if (done === at(0.5)) step(() => crash());
          else if (done === at(0.75)) step(() => void sh('chattr', '-i', files.db));
          break;
      }
    };
    const load = await runLoad({
      baseUrl: () => `http://127.0.0.1:${port}`,
      participants: options.participants,
      concurrency: options.concurrency ?? 25,
      seed: options.seed ?? kind,
      onReply,
    });
    await busy;
    // Faults that the run did not reach their end of are lifted before the study is opened again.
    if (kind === 'immutable-db') sh('chattr', '-i', files.db);
    if (kind === 'disk-full') sh('mount', '-o', 'remount,size=64m', dir);
    if (kind === 'read-only' && faultOn) {
      unmountAll(dir);
      mounted.pop();
    }
    if (server) {
      const s: ServerProcess = server;
      await stopServer(s);
      collect(s);
    }
    const check = await checkRun(dir, made.manifest, load);
    return {
      kind,
      participants: options.participants,
      load,
      check,
      kills,
      refusals,
      storageLog: stderr
        .join('')
        .split('\n')
        .filter((l) => l.startsWith('study storage:')),
    };
  } finally {
    const s: ServerProcess | null = server;
    if (s) await killServer(s).catch(() => {});
    try {
      sh('chattr', '-i', files.db);
    } catch {
      // not immutable, or no chattr
    }
    // The run's folder last, whatever the bookkeeping says: a bind copy propagated before the mount was
    // made private can outlive the fault's own unmount, and the folder cannot be removed under it.
    for (const m of [...mounted.reverse(), dir])
      try {
        unmountAll(m);
      } catch {
        // already unmounted
      }
    rmSync(dir, { recursive: true, force: true });
    rmSync(made.dir, { recursive: true, force: true });
  }
}

/** One line per run: the counts the issue asks for. */
export function reportLine(r: FaultReport): string {
  const c = r.check;
  return `${r.kind}: ${r.participants} participants, ${r.load.requests} replies, ${c.ackedAnswers} answers acknowledged, ${c.storedAnswers} stored; lost ${c.lost}, duplicates ${c.duplicates}, 5xx ${r.refusals} (untruthful ${c.untruthful5xx}), kills ${r.kills}, resent ${r.load.resent}, opened ${c.opened === true ? 'yes' : c.opened}; storage log: ${r.storageLog.length} line(s)`;
}

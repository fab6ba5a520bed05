/**
 * The study server as a user runs it (`npm run study:serve`, src/cli/study-serve.ts) in a child process
 * on a fixed port, so it can be SIGKILLed and started again where clients reconnect.
 */
import { type ChildProcess, spawn } from 'node:child_process';
import { createServer } from 'node:net';
import path from 'node:path';

const ROOT = path.resolve(import.meta.dirname, '../../..');

export async function freePort(): Promise<number> {
  return new Promise((resolve, reject) => {
    const s = createServer();
    s.once('error', reject);
    s.listen(0, '127.0.0.1', () => {
      const a = s.address();
      const port = typeof a === 'object' && a ? a.port : 0;
      s.close(() => resolve(port));
    });
  });
}

export interface ServerProcess {
  url: string;
  child: ChildProcess;
  /** What the server wrote to stderr (storage failures are logged there). */
  stderr: string[];
  exited: Promise<number | null>;
}

/**
 * Starts `study:serve` on `port` with limits raised (every client comes from 127.0.0.1); resolves once
 * it listens. Rejects with its stderr when it exits before that.
 */
export function startServer(
  studyDir: string,
  port: number,
  options: { adminToken?: string; env?: NodeJS.ProcessEnv } = {},
): Promise<ServerProcess> {
  const child = spawn(
    process.execPath,
    [
      '--import',
      'tsx',
      path.join(ROOT, 'src/cli/study-serve.ts'),
      '--study',
      studyDir,
      '--port',
      String(port),
      '--no-build',
      '--dist',
      path.join(studyDir, 'no-page'),
      '--sessions-per-ip',
      '1000000000',
      '--requests-per-ip',
      '1000000000',
      '--admin-token',
      options.adminToken ?? 'load-admin',
    ],
    { cwd: ROOT, stdio: ['ignore', 'pipe', 'pipe'], env: { ...process.env, ...options.env } },
  );
  const stderr: string[] = [];
  child.stderr!.on('data', (d: Buffer) => stderr.push(String(d)));
  // 'close', not 'exit': the process's stderr is read to its end first (the storage log is checked).
  const exited = new Promise<number | null>((r) => child.on('close', (code) => r(code)));
  return new Promise((resolve, reject) => {
    let out = '';
    child.stdout!.on('data', (d: Buffer) => {
      out += String(d);
      const m = /participants: (http:\/\/\S+?)\/?\n/.exec(out);
      if (m) resolve({ url: m[1], child, stderr, exited });
    });
    void exited.then((code) =>
      reject(new Error(`study:serve exited (${code}) before listening:\n${stderr.join('')}${out}`)),
    );
  });
}

/** SIGKILL, then wait until the process is gone. */
export async function killServer(s: ServerProcess): Promise<void> {
  s.child.kill('SIGKILL');
  await s.exited;
}

/** SIGTERM (the server's own shutdown: final snapshot), then wait. */
export async function stopServer(s: ServerProcess): Promise<void> {
  s.child.kill('SIGTERM');
  await s.exited;
}

import { readFileSync } from 'node:fs';

/**
 * The fields of /proc/<pid>/stat after the command name (which may hold spaces and parentheses): [0] the
 * state, [1] the parent's pid, [11] and [12] utime and stime in clock ticks (100 per second). Throws where
 * the process or /proc is missing.
 */
export function procStatFields(pid: number | string): string[] {
  const stat = readFileSync(`/proc/${pid}/stat`, 'utf8');
  return stat.slice(stat.lastIndexOf(')') + 2).split(' ');
}

/** CPU time (user + system, ms) a process has used so far, from procStatFields. */
export const procCpuMs = (f: readonly string[]): number => ((Number(f[11]) + Number(f[12])) * 1000) / 100;

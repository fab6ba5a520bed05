/**
 * What the command-line tools share around node:util's parseArgs: a usage error (the message and the
 * usage on stderr, exit code 2) and integer options.
 */
import { type ParseArgsConfig, parseArgs } from 'node:util';

export type UsageError = (message: string) => never;

/** A usage error of the tool `name` (prefixed to the message; none when empty). */
export function usageError(name: string, usage: string): UsageError {
  return (message: string): never => {
    process.stderr.write(`${name ? `${name}: ` : ''}${message}\n${usage}\n`);
    process.exit(2);
  };
}

/** parseArgs, with a malformed command line (an unknown option, a missing value) as a usage error. */
export function parseCli<T extends ParseArgsConfig>(
  fail: UsageError,
  config: T,
): ReturnType<typeof parseArgs<T>> {
  try {
    return parseArgs(config);
  } catch (e) {
    return fail((e as Error).message);
  }
}

/** An integer option of at least `min` (undefined when absent), else a usage error naming it. */
export function intOption(
  fail: UsageError,
  name: string,
  value: string | boolean | undefined,
  min: number,
): number | undefined {
  if (value === undefined) return undefined;
  const n = Number(value);
  if (typeof value !== 'string' || !Number.isInteger(n) || n < min)
    fail(`--${name} must be an integer >= ${min}, got "${value}"`);
  return n;
}

import { FormatError } from '../../src/core/errors.ts';

/** Runs `fn` and returns the FormatError it throws; fails the test if it throws nothing or something else. */
export function formatError(fn: () => unknown): FormatError {
  try {
    fn();
  } catch (e) {
    if (e instanceof FormatError) return e;
    throw e;
  }
  throw new Error('expected a FormatError');
}
